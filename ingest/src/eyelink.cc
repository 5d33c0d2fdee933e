// SR Research EyeLink ASC (edf2asc output), plain or gzip-compressed.
//
// Samples are gaze positions on the display in pixels (DISPLAY_COORDS; origin top-left, +y down)
// per recorded eye, with pupil size (area or diameter, as the PUPIL line says). The sample layout
// follows each block's SAMPLES line: eyes, rate, and the optional VEL, RES, INPUT and HTARGET
// (remote mode) columns. "." is a missing value -> kLoss; samples inside the parser's blinks ->
// kBlink. With IngestOptions::screen set, each eye also gets a head-frame direction (eye on the
// screen's normal through its centre). Without it, the angular resolution the tracker wrote on its
// END lines (RES, px/deg at the screen centre) and DISPLAY_COORDS / GAZE_COORDS give an equivalent geometry
// (at a nominal 1 m), so directions are known in either case; the conversion says which was used. MSG ->
// "message" markers, START/END -> "block_start" / "block_end" markers (and declared pauses), INPUT -> "input"
// markers. The parser's EFIX, ESACC and EBLINK lines become vendor events with the values exactly as written.
#include <cmath>
#include <cstdio>

#include "readers.h"

namespace regard::ingest::detail {
namespace {

struct Layout {
  bool eye[2] = {false, false};  // left, right
  bool vel = false, res = false, input = false, htarget = false;
  double rate = kNaN;
  int eyes() const { return int(eye[0]) + int(eye[1]); }
  std::size_t numeric() const {  // leading numeric fields of a sample line
    return 1 + 3 * static_cast<std::size_t>(eyes()) + (vel ? 2 * static_cast<std::size_t>(eyes()) : 0) +
           (res ? 2 : 0) + (input ? 1 : 0);
  }
};

// "." (or an empty field) is missing; anything else must be a number.
bool Value(std::string_view s, double* out) {
  if (s == "." || s.empty()) {
    *out = kNaN;
    return true;
  }
  return ParseDouble(s, out);
}

// Rest of the line after the first `n` whitespace-separated tokens.
std::string_view AfterTokens(std::string_view line, int n) {
  std::size_t i = 0;
  for (int k = 0; k < n; ++k) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
  }
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
  return line.substr(i);
}

}  // namespace

Status ReadEyeLink(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "SR Research EyeLink";
  info.clock = "EyeLink tracker clock (ms)";
  info.plane = PlaneKind::kScreenPixels;
  info.head_frame = "eye on the screen's normal through its centre, at the screen distance";
  info.conversions = {"'.' -> missing (loss); samples inside EBLINK -> blink",
                      "MSG/INPUT/START/END -> markers; EFIX/ESACC/EBLINK -> vendor events as written"};
  if (ctx.options.screen) {
    info.screen = ctx.options.screen;
    info.conversions.push_back("screen pixels -> head-frame directions with the given screen geometry");
  }
  const bool directions = info.screen && info.screen->valid();

  MalformedRows bad(ctx.options, in.name());
  double res_sum[2] = {0, 0};
  int res_blocks = 0;
  double display_w = 0, display_h = 0;  // from DISPLAY_COORDS (or GAZE_COORDS)
  bool display_from_display_coords = false;
  Layout layout;
  bool have_layout = false, saw_header = false;
  std::vector<std::string_view> tok;
  std::string_view line;
  std::int64_t lines = 0;
  while (in.Next(&line)) {
    ++lines;
    if (line.empty()) continue;
    const char c0 = line[0];
    if (c0 >= '0' && c0 <= '9') {  // a sample line
      if (!have_layout) {
        REGARD_RETURN_IF_ERROR(bad.Report(in.line_number(), "a sample line before any SAMPLES line"));
        continue;
      }
      SplitWhitespace(line, &tok);
      const std::size_t need = layout.numeric();
      std::string problem;
      double v[16];
      Timestamp sample_time = 0;
      if (tok.size() < need) {
        problem = "expected at least " + std::to_string(need) +
                  " fields for this block's SAMPLES layout, got " + std::to_string(tok.size());
        if (in.last_line_unterminated()) problem = "the last line is cut off: " + problem;
      } else if (in.last_line_unterminated() && tok.size() == need) {
        // edf2asc ends every sample with its flags ("...", "....."): a last line without them was cut.
        problem = "the last line is cut off: its flags field is missing (its last value may be short)";
      } else {
        for (std::size_t k = 0; k < need && problem.empty(); ++k)
          if (!Value(tok[k], &v[k]) || (k == 0 && !ToTimestamp(v[0], 1e6, &sample_time)))
            problem = k == 0 ? "field 1: expected a time in milliseconds, got " + Quoted(tok[k])
                             : "field " + std::to_string(k + 1) + ": expected a number or '.', got " + Quoted(tok[k]);
      }
      if (!problem.empty()) {
        REGARD_RETURN_IF_ERROR(bad.Report(in.line_number(), problem));
        continue;
      }
      GazeSample s;
      s.time = sample_time;
      std::size_t k = 1;
      for (int e = 0; e < 2; ++e) {
        if (!layout.eye[e]) continue;
        EyeSample& eye = s.eye(e == 0 ? Eye::kLeft : Eye::kRight);
        eye.plane = Vec2f(static_cast<float>(v[k]), static_cast<float>(v[k + 1]));
        eye.pupil = static_cast<float>(v[k + 2]);
        k += 3;
        const bool ok = IsFinite(eye.plane) && !(eye.pupil == 0.0f);
        eye.status = ok ? SampleStatus::kValid : SampleStatus::kLoss;
        if (ok && directions) eye.direction = ScreenPixelToDirection(*info.screen, eye.plane);
      }
      out->samples.Append(s);
      continue;
    }
    SplitWhitespace(line, &tok);
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    auto time_of = [&](std::size_t i, Timestamp* t) {
      double ms;
      return i < tok.size() && ParseDouble(tok[i], &ms) && ToTimestamp(ms, 1e6, t);
    };
    if (key == "**") {
      saw_header = true;
      std::string_view rest = AfterTokens(line, 1);
      if (rest.rfind("EYELINK", 0) == 0) info.device = "SR Research " + std::string(rest);
      continue;
    }
    if (key == "MSG" || key == "INPUT" || key == "BUTTON") {
      Timestamp t;
      if (!time_of(1, &t)) {
        REGARD_RETURN_IF_ERROR(
            bad.Report(in.line_number(), std::string(key) + ": expected a time in ms after it"));
        continue;
      }
      std::string text(AfterTokens(line, 2));
      if (key == "MSG" && tok.size() >= 7 && (tok[2] == "DISPLAY_COORDS" || tok[2] == "GAZE_COORDS")) {
        // "0 0 1023 767" or "0.00 0.00 1024.00 768.00" (both seen): the size is the even one of
        // x2 - x1 and x2 - x1 + 1. DISPLAY_COORDS wins over GAZE_COORDS.
        double x1, y1, x2, y2;
        const bool display = tok[2] == "DISPLAY_COORDS";
        if (ParseDouble(tok[3], &x1) && ParseDouble(tok[4], &y1) && ParseDouble(tok[5], &x2) &&
            ParseDouble(tok[6], &y2) && (display || !display_from_display_coords)) {
          auto size = [](double span) { return std::lround(span + 1) % 2 == 0 ? span + 1 : span; };
          display_w = size(x2 - x1), display_h = size(y2 - y1);
          display_from_display_coords = display_from_display_coords || display;
          if (directions && (std::lround(display_w) != info.screen->width_px ||
                             std::lround(display_h) != info.screen->height_px))
            info.warnings.push_back(std::string(tok[2]) + " " + std::to_string(std::lround(display_w)) + "x" +
                                    std::to_string(std::lround(display_h)) +
                                    " differ from the screen geometry given");
        }
      }
      out->markers.push_back(
          {t, key == "MSG" ? "message" : (key == "INPUT" ? "input" : "button"), std::move(text)});
      continue;
    }
    if (key == "START" || key == "END") {
      Timestamp t;
      if (!time_of(1, &t)) {
        REGARD_RETURN_IF_ERROR(
            bad.Report(in.line_number(), std::string(key) + ": expected a time in ms after it"));
        continue;
      }
      if (key == "START") ctx.pauses.push_back(t);
      if (key == "END") {  // END <t> SAMPLES EVENTS RES <x> <y>
        for (std::size_t k = 2; k + 2 < tok.size(); ++k) {
          double rx, ry;
          if (tok[k] == "RES" && ParseDouble(tok[k + 1], &rx) && ParseDouble(tok[k + 2], &ry) && rx > 0 &&
              ry > 0) {
            res_sum[0] += rx, res_sum[1] += ry, ++res_blocks;
            break;
          }
        }
      }
      out->markers.push_back(
          {t, key == "START" ? "block_start" : "block_end", std::string(AfterTokens(line, 2))});
      continue;
    }
    if (key == "SAMPLES") {
      Layout l;
      for (std::size_t i = 1; i < tok.size(); ++i) {
        if (tok[i] == "LEFT")
          l.eye[0] = true;
        else if (tok[i] == "RIGHT")
          l.eye[1] = true;
        else if (tok[i] == "VEL")
          l.vel = true;
        else if (tok[i] == "RES")
          l.res = true;
        else if (tok[i] == "INPUT")
          l.input = true;
        else if (tok[i] == "HTARGET")
          l.htarget = true;
        else if (tok[i] == "RATE" && i + 1 < tok.size())
          ParseDouble(tok[i + 1], &l.rate);
      }
      if (l.eyes() == 0) {
        REGARD_RETURN_IF_ERROR(bad.Report(in.line_number(), "SAMPLES: expected LEFT and/or RIGHT"));
        continue;
      }
      layout = l;
      have_layout = true;
      const unsigned fields = field::kPlane | field::kPupil | (directions ? field::kDirection : 0u);
      if (l.eye[0]) out->samples.Configure(Eye::kLeft, fields);
      if (l.eye[1]) out->samples.Configure(Eye::kRight, fields);
      if (out->samples.empty()) ReserveSamples(in, 32, out);
      if (std::isnan(info.declared_rate_hz))
        info.declared_rate_hz = l.rate;
      else if (info.declared_rate_hz != l.rate && std::isfinite(l.rate))
        info.warnings.push_back("blocks declare different sampling rates (" +
                                std::to_string(info.declared_rate_hz) + " and " + std::to_string(l.rate) +
                                " Hz)");
      continue;
    }
    if (key == "PUPIL" && tok.size() >= 2) {
      info.pupil_unit = tok[1] == "AREA" ? "area (arbitrary units)" : "diameter (arbitrary units)";
      continue;
    }
    if (key == "EFIX" || key == "ESACC" || key == "EBLINK") {
      VendorEvent e;
      e.kind = key == "EFIX"    ? EventKind::kFixation
               : key == "ESACC" ? EventKind::kSaccade
                                : EventKind::kBlink;
      const std::size_t need = key == "EFIX" ? 8 : key == "ESACC" ? 11 : 5;
      double v[11];
      std::string problem;
      if (tok.size() < need || (tok[1] != "L" && tok[1] != "R")) {
        problem = std::string(key) + ": expected an eye (L or R) and " + std::to_string(need - 2) + " values";
      } else {
        for (std::size_t k = 2; k < need && problem.empty(); ++k)
          if (!Value(tok[k], &v[k]) || (k < 4 && !ToTimestamp(v[k], 1e6, k == 2 ? &e.start : &e.end)) ||
              (k == 4 && !std::isfinite(v[k])))
            problem = std::string(key) + ": field " + std::to_string(k + 1) + ": expected a number, got " +
                      Quoted(tok[k]);
      }
      if (!problem.empty()) {
        REGARD_RETURN_IF_ERROR(bad.Report(in.line_number(), problem));
        continue;
      }
      e.eye = tok[1] == "L" ? Eye::kLeft : Eye::kRight;
      e.duration_ms = v[4];
      if (e.kind == EventKind::kFixation) {
        e.position = Vec2d(v[5], v[6]);
        e.pupil = v[7];
      } else if (e.kind == EventKind::kSaccade) {
        e.position = Vec2d(v[5], v[6]);
        e.end_position = Vec2d(v[7], v[8]);
        e.amplitude_deg = v[9];
        e.peak_velocity_deg_s = v[10];
      }
      out->events.push_back(e);
      continue;
    }
    // Everything else (calibration report lines, SFIX/SSACC/SBLINK, PRESCALER, EVENTS, ...) carries
    // nothing the canonical recording keeps.
  }
  REGARD_RETURN_IF_ERROR(FinishInput(in, ctx.options, &info));
  bad.Finish(&info);
  if (lines == 0) return ParseError(in.name() + ": the file is empty (expected an EyeLink ASC file)");
  if (out->samples.empty()) {
    return ParseError(
        in.name() + (saw_header ? ": no sample lines (the ASC file may have been converted with events only)"
                                : ": no sample lines (expected an EyeLink ASC file)"));
  }
  MarkBlinks(out->events, &out->samples);
  if (!directions && res_blocks > 0 && display_w > 0 && display_h > 0) {
    // One pixel at the centre spans 1/RES degrees: at a nominal 1 m the screen is
    // width_px × tan(1°/RES_x) wide (only the ratio to the distance matters for angles).
    const double rx = res_sum[0] / res_blocks, ry = res_sum[1] / res_blocks;
    ScreenGeometry g{display_w * std::tan(DegToRad(1.0 / rx)), display_h * std::tan(DegToRad(1.0 / ry)),
                     static_cast<int>(std::lround(display_w)), static_cast<int>(std::lround(display_h)), 1.0};
    info.screen = g;
    char note[160];
    std::snprintf(
        note, sizeof note,
        "screen pixels -> head-frame directions from the tracker's RES (%.2f x %.2f px/deg at the centre)",
        rx, ry);
    info.conversions.push_back(note);
    for (Eye e : {Eye::kLeft, Eye::kRight}) {
      if (!out->samples.has(e)) continue;
      out->samples.Configure(e, field::kDirection);
      EyeColumns& c = out->samples.mutable_eye(e);
      for (std::size_t i = 0; i < c.status.size(); ++i)
        if (IsFinite(c.plane[i])) c.direction[i] = ScreenPixelToDirection(g, c.plane[i]);
    }
  }
  return OkStatus();
}

}  // namespace regard::ingest::detail
