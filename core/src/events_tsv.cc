#include "regard/core/events_tsv.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string_view>

#include "regard/core/files.h"

namespace regard {
namespace {

const char* const kColumns[] = {"onset",
                                "duration",
                                "trial_type",
                                "first_sample",
                                "last_sample",
                                "start_ns",
                                "duration_ns",
                                "frame",
                                "direction_x",
                                "direction_y",
                                "direction_z",
                                "dispersion_deg",
                                "por_x",
                                "por_y",
                                "por_z",
                                "object",
                                "left_origin_x",
                                "left_origin_y",
                                "left_origin_z",
                                "left_direction_x",
                                "left_direction_y",
                                "left_direction_z",
                                "right_origin_x",
                                "right_origin_y",
                                "right_origin_z",
                                "right_direction_x",
                                "right_direction_y",
                                "right_direction_z",
                                "head_tx",
                                "head_ty",
                                "head_tz",
                                "head_qw",
                                "head_qx",
                                "head_qy",
                                "head_qz",
                                "uv_u",
                                "uv_v",
                                "local_x",
                                "local_y",
                                "local_z",
                                "depth_m",
                                "depth_sigma_m",
                                "por_status",
                                "trial",
                                "condition"};
constexpr std::size_t kNumColumns = sizeof(kColumns) / sizeof(kColumns[0]);
// Files written before the trial and condition columns were added end after por_status.
constexpr std::size_t kNumColumnsV2 = kNumColumns - 2;
// Files written before the point-of-regard columns were added end after head_qz.
constexpr std::size_t kNumColumnsV1 = 35;

std::string Cell(std::string s) {
  if (s.empty()) return "n/a";
  for (char& ch : s)
    if (ch == '\t' || ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

void Put(std::string* out, double v) {
  if (!std::isfinite(v)) {
    *out += "n/a";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void Put3(std::string* out, const Vec3d& v) {
  for (int k = 0; k < 3; ++k) {
    *out += '\t';
    Put(out, v[k]);
  }
}

Result<EventKind> KindFrom(std::string_view s) {
  if (s == "fixation") return EventKind::kFixation;
  if (s == "saccade") return EventKind::kSaccade;
  if (s == "pursuit") return EventKind::kPursuit;
  if (s == "blink") return EventKind::kBlink;
  if (s == "pso") return EventKind::kPso;
  return InvalidArgument("expected fixation, saccade, pso, pursuit or blink");
}

}  // namespace

Status WriteEventsTsv(const std::vector<ViewingEvent>& events, Timestamp recording_start,
                      const std::filesystem::path& path) {
  std::string out;
  for (std::size_t c = 0; c < kNumColumns; ++c) out += std::string(c ? "\t" : "") + kColumns[c];
  out += '\n';
  for (const ViewingEvent& e : events) {
    Put(&out, ToSeconds(e.start - recording_start));
    out += '\t';
    Put(&out, ToSeconds(e.duration));
    out += std::string("\t") + ToString(e.type) + "\t" + std::to_string(e.first_sample) + "\t" +
           std::to_string(e.last_sample) + "\t" + std::to_string(e.start) + "\t" +
           std::to_string(e.duration) + "\t" + ToString(e.frame);
    Put3(&out, e.direction);
    out += '\t';
    Put(&out, e.dispersion_deg);
    Put3(&out, e.point_of_regard.value_or(Vec3d(kNaN)));
    out += '\t';
    out += Cell(e.object);
    for (int k = 0; k < 2; ++k) {
      Put3(&out, e.eye_origin[static_cast<std::size_t>(k)]);
      Put3(&out, e.eye_direction[static_cast<std::size_t>(k)]);
    }
    const Rigid3d pose = e.world_from_head.value_or(Rigid3d{Quatd(kNaN, kNaN, kNaN, kNaN), Vec3d(kNaN)});
    Put3(&out, pose.translation);
    for (double q : {pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z}) {
      out += '\t';
      Put(&out, q);
    }
    for (double v : {e.uv.x, e.uv.y}) {
      out += '\t';
      Put(&out, v);
    }
    Put3(&out, e.local_point);
    for (double v : {e.depth_m, e.depth_sigma_m}) {
      out += '\t';
      Put(&out, v);
    }
    out += '\t';
    out += Cell(ToString(e.por_status));
    out += '\t';
    out += Cell(e.trial);
    out += '\t';
    out += Cell(e.condition);
    out += '\n';
  }
  return WriteFileAtomically(path, out);
}

Result<std::vector<ViewingEvent>> ReadEventsTsv(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFound(path.string() + ": cannot open");
  std::string line;
  std::vector<std::string_view> cells;
  auto split = [&](std::string_view l) {
    cells.clear();
    std::size_t b = 0;
    for (;;) {
      std::size_t e = l.find('\t', b);
      cells.push_back(l.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
      if (e == std::string_view::npos) break;
      b = e + 1;
    }
  };
  if (!std::getline(f, line))
    return ParseError(path.string() + ": empty file (expected an events.tsv header)");
  split(line);
  const std::size_t columns = cells.size();
  if (columns != kNumColumns && columns != kNumColumnsV2 && columns != kNumColumnsV1)
    return ParseError(path.string() + ":1: expected the " + std::to_string(kNumColumns) +
                      " regard events.tsv columns");
  for (std::size_t c = 0; c < columns; ++c)
    if (cells[c] != kColumns[c])
      return ParseError(path.string() + ":1: column " + std::to_string(c + 1) + ": expected '" + kColumns[c] +
                        "', got '" + std::string(cells[c]) + "'");
  std::vector<ViewingEvent> events;
  std::int64_t line_no = 1;
  while (std::getline(f, line)) {
    ++line_no;
    // Every line regard writes ends with a newline: one without it was cut off (a number in its last
    // column may have lost digits), so it is an error, not a short value.
    if (f.eof() && !line.empty())
      return ParseError(path.string() + ":" + std::to_string(line_no) +
                        ": the last line is cut off (no line ending)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    split(line);
    const std::string where = path.string() + ":" + std::to_string(line_no) + ": ";
    if (cells.size() != columns)
      return ParseError(where + "expected " + std::to_string(columns) + " fields, got " +
                        std::to_string(cells.size()));
    std::size_t col = 0;
    std::string problem;
    auto num = [&](std::size_t c) {
      std::string_view s = cells[c];
      if (s == "n/a") return kNaN;
      double v = 0;
      auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        if (problem.empty())
          problem = "column '" + std::string(kColumns[c]) + "': expected a number or n/a, got '" +
                    std::string(s) + "'";
      return v;
    };
    auto integer = [&](std::size_t c) {
      std::string_view s = cells[c];
      std::int64_t v = 0;
      auto r = std::from_chars(s.data(), s.data() + s.size(), v);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        if (problem.empty())
          problem =
              "column '" + std::string(kColumns[c]) + "': expected an integer, got '" + std::string(s) + "'";
      return v;
    };
    auto vec = [&](std::size_t c) { return Vec3d(num(c), num(c + 1), num(c + 2)); };
    ViewingEvent e;
    auto kind = KindFrom(cells[2]);
    if (!kind.ok())
      return ParseError(where + "column 'trial_type': " + kind.status().message() + ", got '" +
                        std::string(cells[2]) + "'");
    e.type = *kind;
    e.first_sample = integer(3);
    e.last_sample = integer(4);
    e.start = integer(5);
    e.duration = integer(6);
    if (cells[7] != "head" && cells[7] != "world")
      return ParseError(where + "column 'frame': expected head or world, got '" + std::string(cells[7]) +
                        "'");
    e.frame = cells[7] == "head" ? GazeFrame::kHead : GazeFrame::kWorld;
    e.direction = vec(8);
    e.dispersion_deg = num(11);
    const Vec3d por = vec(12);
    if (std::isfinite(por.x)) e.point_of_regard = por;
    e.object = cells[15] == "n/a" ? "" : std::string(cells[15]);
    col = 16;
    for (int k = 0; k < 2; ++k) {
      e.eye_origin[static_cast<std::size_t>(k)] = vec(col);
      e.eye_direction[static_cast<std::size_t>(k)] = vec(col + 3);
      col += 6;
    }
    const Vec3d t = vec(col);
    const Quatd q(num(col + 3), num(col + 4), num(col + 5), num(col + 6));
    if (std::isfinite(t.x) && std::isfinite(q.w)) e.world_from_head = Rigid3d{q, t};
    if (columns >= kNumColumnsV2) {
      col += 7;
      e.uv = Vec2d(num(col), num(col + 1));
      e.local_point = vec(col + 2);
      e.depth_m = num(col + 5);
      e.depth_sigma_m = num(col + 6);
      if (const std::string_view status = cells[col + 7];
          status != "n/a" && !ParsePorStatus(status, &e.por_status))
        return ParseError(where + "column 'por_status': expected n/a or one of " + PorStatusNames() + ", got '" +
                          std::string(status) + "'");
    }
    if (columns == kNumColumns) {
      e.trial = cells[col + 8] == "n/a" ? "" : std::string(cells[col + 8]);
      e.condition = cells[col + 9] == "n/a" ? "" : std::string(cells[col + 9]);
    }
    if (!problem.empty()) return ParseError(where + problem);
    events.push_back(e);
  }
  return events;
}

}  // namespace regard
