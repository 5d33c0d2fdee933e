#include "regard/core/segments.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <regex>

namespace regard {
namespace {

// "name", or "name#2", "name#3" where the name was taken before.
std::string Unique(const std::string& name, std::map<std::string, int>* seen) {
  const int n = ++(*seen)[name];
  if (n == 1) return name;
  std::string out = name;
  out += '#';
  out += std::to_string(n);
  return out;
}

std::string Seconds(Timestamp t, Timestamp origin) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", ToSeconds(t - origin));
  return buf;
}

Result<std::regex> Compile(const std::string& pattern, const char* what) {
  try {
    return std::regex(pattern, std::regex::ECMAScript);
  } catch (const std::regex_error& e) {
    return InvalidArgument(std::string(what) + " pattern '" + pattern + "' is not a regular expression: " + e.what());
  }
}

}  // namespace

Result<std::vector<Segment>> SegmentsFromMarkers(const std::vector<Marker>& markers, const MarkerTrials& o,
                                                 Timestamp recording_end, std::vector<std::string>* warnings) {
  if (o.start.empty()) return InvalidArgument("trials from markers need a start pattern");
  REGARD_ASSIGN_OR_RETURN(const std::regex start, Compile(o.start, "the trials' start"));
  std::regex end, condition;
  if (!o.end.empty()) {
    REGARD_ASSIGN_OR_RETURN(end, Compile(o.end, "the trials' end"));
  }
  if (!o.condition.empty()) {
    REGARD_ASSIGN_OR_RETURN(condition, Compile(o.condition, "the conditions'"));
  }
  std::vector<const Marker*> sorted;
  for (const Marker& m : markers)
    if (o.kind.empty() || m.kind == o.kind) sorted.push_back(&m);
  std::stable_sort(sorted.begin(), sorted.end(), [](const Marker* a, const Marker* b) { return a->time < b->time; });
  std::vector<Segment> out;
  std::map<std::string, int> seen;
  bool open = false;
  auto close = [&](Timestamp t) {
    out.back().end = t;
    open = false;
  };
  std::smatch m;
  for (const Marker* mk : sorted) {
    if (std::regex_search(mk->text, m, start)) {
      if (open) {
        if (warnings && !o.end.empty())
          warnings->push_back("trial '" + out.back().trial + "' has no end marker before the next trial starts");
        close(mk->time);
      }
      const std::string name = m.size() > 1 && m[1].matched ? m[1].str() : std::to_string(out.size() + 1);
      out.push_back({Unique(name, &seen), "", mk->time, recording_end});
      open = true;
      continue;
    }
    if (!open) continue;
    if (!o.end.empty() && std::regex_search(mk->text, m, end)) {
      close(mk->time);
      continue;
    }
    if (!o.condition.empty() && out.back().condition.empty() && std::regex_search(mk->text, m, condition))
      out.back().condition = m.size() > 1 && m[1].matched ? m[1].str() : m[0].str();
  }
  if (open && warnings && !o.end.empty())
    warnings->push_back("trial '" + out.back().trial + "' has no end marker: it ends with the recording");
  std::erase_if(out, [](const Segment& s) { return s.end <= s.start; });
  return out;
}

std::vector<Segment> SegmentsFromLabels(const SampleLabels& labels, const std::vector<Timestamp>& times,
                                        Timestamp recording_end) {
  std::vector<Segment> out;
  std::map<std::string, int> seen;
  const std::size_t n = std::min(labels.codes.size(), times.size());
  for (std::size_t i = 0; i < n;) {
    const std::uint32_t code = labels.codes[i];
    std::size_t j = i + 1;
    while (j < n && labels.codes[j] == code) ++j;
    if (code != 0 && code < labels.dictionary.size())
      out.push_back({Unique(labels.dictionary[code], &seen), "", times[i], j < n ? times[j] : recording_end});
    i = j;
  }
  std::erase_if(out, [](const Segment& s) { return s.end <= s.start; });
  return out;
}

std::vector<Segment> FixedWindows(Timestamp start, Timestamp end, Duration window) {
  std::vector<Segment> out;
  if (window <= 0) return out;
  for (Timestamp t = start; t < end; t += window)
    out.push_back({std::to_string(out.size() + 1), "", t, std::min(end, t + window)});
  return out;
}

std::string CheckSegments(const std::vector<Segment>& s, Timestamp origin) {
  std::map<std::string, std::size_t> names;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].trial.empty()) return "trial " + std::to_string(i + 1) + " has no name";
    if (auto [it, fresh] = names.emplace(s[i].trial, i); !fresh) return "trial '" + s[i].trial + "' is named twice";
    if (s[i].end <= s[i].start)
      return "trial '" + s[i].trial + "' ends (" + Seconds(s[i].end, origin) + ") before it starts (" +
             Seconds(s[i].start, origin) + ")";
    if (i > 0 && s[i].start < s[i - 1].end)
      return "trials '" + s[i - 1].trial + "' and '" + s[i].trial + "' overlap at " + Seconds(s[i].start, origin) +
             " (trials are in time order and do not overlap)";
  }
  return "";
}

int SegmentAt(const std::vector<Segment>& s, Timestamp t) {
  auto it = std::upper_bound(s.begin(), s.end(), t, [](Timestamp x, const Segment& seg) { return x < seg.start; });
  if (it == s.begin()) return -1;
  --it;
  return t < it->end ? static_cast<int>(it - s.begin()) : -1;
}

}  // namespace regard
