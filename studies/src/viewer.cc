#include "regard/studies/viewer.h"

#include <nlohmann/json.hpp>

#include "regard/core/files.h"
#include "report.h"

namespace regard::studies {
namespace {

namespace fs = std::filesystem;
using internal::Base64;
using internal::Escape;
using nlohmann::json;

// JSON inside a <script>: "</" would end the script.
std::string ScriptJson(const json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') out += "\\";
  }
  return out;
}

// The folder `page` lies in, back to the results: "" or "../../".
std::string UpTo(const fs::path& page) {
  std::string up;
  for (fs::path p = page.parent_path(); !p.empty(); p = p.parent_path()) up += "../";
  return up;
}

std::string PageHtml(const std::string& title, const std::string& up, const std::string& initial) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
         "content=\"width=device-width,initial-scale=1\"><title>" +
         Escape(title) +
         "</title>\n<style>\n"
         "html,body{margin:0;height:100%;font:14px/1.4 system-ui,sans-serif;color:#222}\n"
         "body{display:flex;flex-direction:column}\n"
         "header{display:flex;flex-wrap:wrap;gap:1em;align-items:center;padding:.5em 1em;border-bottom:1px "
         "solid #ddd}\n"
         "header h1{font-size:1.1em;margin:0}main{flex:1;display:flex;min-height:0}\n"
         "#scene{flex:1;min-width:0;height:100%;display:block;cursor:grab}\n"
         "aside{width:300px;padding:.5em 1em;border-left:1px solid #ddd;overflow:auto}\n"
         "#legend{display:flex;align-items:center;gap:.4em}#legend-bar{width:180px;height:12px;border:1px "
         "solid #999}\n"
         "#legend-units{color:#666;font-size:.85em}.hint{color:#666}td{padding:.15em .4em}td.num{text-align:"
         "right}\n"
         "#message{background:#fee;color:#900;padding:.5em 1em}\n"
         "#stage{flex:1;min-width:0;position:relative;display:flex}\n"
         "#loading{position:absolute;inset:0;display:flex;align-items:center;justify-content:center;"
         "flex-direction:column;gap:.6em;background:rgba(244,244,244,.85);color:#444}\n"
         "#loading[hidden]{display:none}#loading-bar{width:240px;height:6px;background:#ddd;overflow:hidden}"
         "#loading-fill{height:100%;width:0;background:#4a7;transition:width .3s}\n"
         "</style></head><body>\n"
         "<header><h1>" +
         Escape(title) +
         "</h1><label>View <select id=\"view\"></select></label>"
         "<label><input type=\"checkbox\" id=\"heat\" checked> heat map</label>"
         "<span id=\"legend\"><span id=\"legend-low\"></span><span id=\"legend-bar\"></span><span "
         "id=\"legend-high\"></span> <span id=\"legend-units\"></span></span>"
         "<a href=\"" +
         up +
         "index.html\">report</a></header>\n"
         "<div id=\"message\" hidden></div>\n"
         "<main><div id=\"stage\"><canvas id=\"scene\"></canvas><div id=\"loading\"><div "
         "id=\"loading-text\">Loading the viewer…</div><div id=\"loading-bar\"><div "
         "id=\"loading-fill\"></div></div></div></div><aside><h2>Object</h2><div id=\"info\"><p "
         "class=\"hint\">Click "
         "an "
         "object for its figures.</p></div><p class=\"hint\" id=\"controls-hint\">Drag to orbit, wheel to zoom, "
         "right-drag to pan.</p></aside></main>\n"
         "<script src=\"" +
         up + "viewer/views.js\"></script>\n<script>window.REGARD_VIEWER = Object.assign({}, " +
         "window.REGARD_VIEWER_CONFIG, {base: " + ScriptJson(up + "viewer/") +
         ", initial: " + ScriptJson(initial) + "});</script>\n<script src=\"" + up +
         "viewer/regard-viewer.js\"></script>\n</body></html>\n";
}

}  // namespace

Result<std::string> FindViewerScript() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("REGARD_VIEWER_JS")) candidates.push_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back((exe.parent_path() / "regard-viewer.js").string());
#ifdef REGARD_VIEWER_JS_PATH
  candidates.push_back(REGARD_VIEWER_JS_PATH);
#endif
  std::string tried;
  for (const std::string& c : candidates) {
    if (fs::exists(c, ec)) return c;
    tried += (tried.empty() ? "" : ", ") + c;
  }
  return NotFound("the web viewer's script regard-viewer.js was not found (looked for " + tried +
                  "; the build makes it with npm, or set REGARD_VIEWER_JS)");
}

Status WriteViewer(const fs::path& results) {
  const fs::path run_file = results / "run.json";
  std::error_code ec;
  if (!fs::exists(run_file, ec))
    return NotFound(results.string() + ": no run.json here (not a results folder of regard run)");
  REGARD_ASSIGN_OR_RETURN(std::string text, ReadWholeFile(run_file));
  json run;
  try {
    run = json::parse(text);
  } catch (const json::exception& e) {
    return ParseError(run_file.string() + ": not JSON (" + e.what() + ")");
  }
  if (!run.contains("viewer") || !run["viewer"].is_object() || !run["viewer"]["views"].is_array())
    return ParseError(run_file.string() + ": no \"viewer\" section with \"views\" (written by regard run " +
                      std::string("of this version; run the study again)"));
  REGARD_ASSIGN_OR_RETURN(std::string script_path, FindViewerScript());
  REGARD_ASSIGN_OR_RETURN(std::string script, ReadWholeFile(script_path));
  json config = run["viewer"];
  const fs::path dir = results / "viewer";
  fs::create_directories(dir / "data", ec);
  if (ec) return IoError((dir / "data").string() + ": cannot create the folder: " + ec.message());
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(dir / "regard-viewer.js", script));
  std::size_t n = 0;
  for (json& v : config["views"]) {
    const std::string key = v.value("key", std::string());
    const fs::path glb = results / v.value("glb", std::string());
    auto bytes = ReadWholeFile(glb);
    if (!bytes.ok()) return NotFound(run_file.string() + ": view '" + key + "': " + bytes.status().message());
    const std::string data = std::to_string(n++);
    v["data"] = data;
    v["bytes"] = bytes->size();  // for the loading indicator
    REGARD_RETURN_IF_ERROR(
        WriteFileAtomically(dir / "data" / (data + ".js"),
                            "regardViewerData(" + ScriptJson(key) + ", \"" + Base64(*bytes) + "\");\n"));
  }
  REGARD_RETURN_IF_ERROR(
      WriteFileAtomically(dir / "views.js", "window.REGARD_VIEWER_CONFIG = " + ScriptJson(config) + ";\n"));
  // The study's name (older results: its file's stem).
  const json provenance = run.contains("provenance") ? run["provenance"] : json::object();
  std::string name = provenance.value("name", std::string());
  if (name.empty()) name = fs::path(provenance.value("study", std::string("study"))).stem().string();
  const std::string title = "study: " + name;
  const json& views = config["views"];
  const std::string first = views.empty() ? "" : views[0].value("key", std::string());
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(results / "viewer.html", PageHtml(title, "", first)));
  for (const json& v : views) {
    const std::string page = v.value("page", std::string());
    if (page.empty()) continue;
    REGARD_RETURN_IF_ERROR(
        WriteFileAtomically(results / page, PageHtml(title + " — " + v.value("label", std::string()),
                                                     UpTo(page), v.value("key", std::string()))));
  }
  return OkStatus();
}

}  // namespace regard::studies
