#include "regard/fixations/agreement.h"

#include <algorithm>
#include <cmath>

namespace regard::fixations {

double CohensKappa(const std::vector<SampleClass>& ref, const std::vector<SampleClass>& det, SampleClass c) {
  const std::size_t n = std::min(ref.size(), det.size());
  if (n == 0) return kNaN;
  double both = 0, only_ref = 0, only_det = 0, neither = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool r = ref[i] == c, d = det[i] == c;
    both += r && d;
    only_ref += r && !d;
    only_det += !r && d;
    neither += !r && !d;
  }
  const double total = static_cast<double>(n);
  const double po = (both + neither) / total;
  const double pr = (both + only_ref) / total, pd = (both + only_det) / total;
  const double pe = pr * pd + (1 - pr) * (1 - pd);
  if (pe >= 1.0) return kNaN;
  return (po - pe) / (1 - pe);
}

std::vector<Interval> RunsOf(const std::vector<SampleClass>& labels, SampleClass c) {
  std::vector<Interval> runs;
  for (std::size_t i = 0; i < labels.size();) {
    if (labels[i] != c) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < labels.size() && labels[j + 1] == c) ++j;
    runs.push_back({static_cast<std::int64_t>(i), static_cast<std::int64_t>(j)});
    i = j + 1;
  }
  return runs;
}

EventMatch MatchEvents(const std::vector<Interval>& ref, const std::vector<Interval>& det) {
  EventMatch m;
  m.reference = static_cast<std::int64_t>(ref.size());
  m.detected = static_cast<std::int64_t>(det.size());
  std::vector<char> used(det.size(), 0);
  double on_sq = 0, off_sq = 0;
  std::size_t k = 0;  // detected events ending before the current reference starts are skipped
  for (const Interval& r : ref) {
    while (k < det.size() && det[k].last < r.first) ++k;
    for (std::size_t j = k; j < det.size() && det[j].first <= r.last; ++j) {
      if (used[j] || det[j].last < r.first) continue;
      used[j] = 1;
      ++m.matched;
      on_sq += std::pow(static_cast<double>(det[j].first - r.first), 2);
      off_sq += std::pow(static_cast<double>(det[j].last - r.last), 2);
      break;
    }
  }
  if (m.detected > 0) m.precision = static_cast<double>(m.matched) / static_cast<double>(m.detected);
  if (m.reference > 0) m.recall = static_cast<double>(m.matched) / static_cast<double>(m.reference);
  if (m.precision + m.recall > 0) m.f1 = 2 * m.precision * m.recall / (m.precision + m.recall);
  if (m.matched > 0) {
    m.onset_rms_samples = std::sqrt(on_sq / static_cast<double>(m.matched));
    m.offset_rms_samples = std::sqrt(off_sq / static_cast<double>(m.matched));
  }
  return m;
}

std::vector<SampleClass> ClassesFromLabels(const SampleLabels& labels,
                                           const std::map<std::string, SampleClass>& table) {
  std::vector<SampleClass> code_class(labels.dictionary.size(), SampleClass::kUnclassified);
  for (std::size_t c = 0; c < labels.dictionary.size(); ++c)
    if (auto it = table.find(labels.dictionary[c]); it != table.end()) code_class[c] = it->second;
  std::vector<SampleClass> out;
  out.reserve(labels.codes.size());
  for (auto c : labels.codes) out.push_back(code_class[c]);
  return out;
}

const std::map<std::string, SampleClass>& AnderssonClasses() {
  static const std::map<std::string, SampleClass> table = {{"1", SampleClass::kFixation},
                                                           {"2", SampleClass::kSaccade},
                                                           {"3", SampleClass::kPso},
                                                           {"4", SampleClass::kPursuit},
                                                           {"5", SampleClass::kBlink}};
  return table;
}

std::vector<Interval> VendorIntervals(const Recording& rec, EventKind kind, Eye eye) {
  const std::vector<Timestamp>& t = rec.samples.time();
  std::vector<Interval> out;
  if (!std::is_sorted(t.begin(), t.end())) return out;
  for (const VendorEvent& e : rec.events) {
    if (e.kind != kind || (eye != Eye::kCombined && e.eye != eye)) continue;
    auto lo = std::lower_bound(t.begin(), t.end(), e.start);
    auto hi = std::upper_bound(lo, t.end(), e.end);
    if (lo == hi) continue;  // no sample inside (an event outside the exported slice)
    out.push_back({lo - t.begin(), hi - t.begin() - 1});
  }
  std::sort(out.begin(), out.end(), [](const Interval& a, const Interval& b) { return a.first < b.first; });
  return out;
}

std::vector<Interval> EventIntervals(const std::vector<ViewingEvent>& events, EventKind kind) {
  std::vector<Interval> out;
  for (const ViewingEvent& e : events)
    if (e.type == kind) out.push_back({e.first_sample, e.last_sample});
  return out;
}

std::vector<SampleClass> ClassesFromVendorEvents(const Recording& rec, EventKind kind, SampleClass cls,
                                                 Eye eye) {
  std::vector<SampleClass> out(rec.samples.size(), SampleClass::kUnclassified);
  const TimeIndex index(rec.samples.time());
  for (const VendorEvent& e : rec.events)
    if (e.kind == kind && (eye == Eye::kCombined || e.eye == eye))
      index.ForEachIn(e.start, e.end, [&](std::size_t i) { out[i] = cls; });
  return out;
}

Result<AgreementReference> LabelReference(const Recording& rec, const std::string& column) {
  for (const SampleLabels& l : rec.labels)
    if (l.name == column) return AgreementReference{ClassesFromLabels(l, AnderssonClasses()), {}, {}};
  return NotFound(rec.info.source_file + ": no label column '" + column +
                  "' (map it under labels: in the column mapping)");
}

AgreementReference VendorReference(const Recording& rec) {
  Eye eye = Eye::kCombined;
  for (const VendorEvent& e : rec.events)
    if (e.kind == EventKind::kFixation) {
      eye = e.eye;
      break;
    }
  return {ClassesFromVendorEvents(rec, EventKind::kFixation, SampleClass::kFixation, eye),
          VendorIntervals(rec, EventKind::kFixation, eye),
          {}};
}

Result<AgreementReference> EventsReference(const Recording& rec, std::vector<ViewingEvent> events,
                                           const std::string& name) {
  std::vector<SampleClass> labels(rec.samples.size(), SampleClass::kUnclassified);
  for (const ViewingEvent& e : events) {
    if (e.first_sample < 0 || e.last_sample >= static_cast<std::int64_t>(labels.size()) ||
        e.first_sample > e.last_sample)
      return InvalidArgument(name + ": event samples " + std::to_string(e.first_sample) + ".." +
                             std::to_string(e.last_sample) + " are outside this recording's " +
                             std::to_string(labels.size()) + " samples");
    const SampleClass c = ClassOf(e.type);
    for (std::int64_t i = e.first_sample; i <= e.last_sample; ++i) labels[static_cast<std::size_t>(i)] = c;
  }
  return AgreementReference{std::move(labels), {}, std::move(events)};
}

std::vector<ClassAgreement> Agree(const AgreementReference& reference, const Detection& detection) {
  const std::vector<SampleClass>& ref = reference.labels;
  std::vector<ClassAgreement> out;
  for (SampleClass c : {SampleClass::kFixation, SampleClass::kSaccade, SampleClass::kPso,
                        SampleClass::kPursuit, SampleClass::kBlink}) {
    std::int64_t in_ref = 0, same = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      in_ref += ref[i] == c;
      same += ref[i] == c && detection.labels[i] == c;
    }
    if (in_ref == 0) continue;
    const EventKind kind = KindOf(c);
    const std::vector<Interval> events = reference.vendor_fixations ? *reference.vendor_fixations
                                         : reference.events         ? EventIntervals(*reference.events, kind)
                                                                    : RunsOf(ref, c);
    out.push_back({c, CohensKappa(ref, detection.labels, c), in_ref,
                   static_cast<double>(same) / static_cast<double>(in_ref),
                   MatchEvents(events, EventIntervals(detection.events, kind))});
  }
  return out;
}

}  // namespace regard::fixations
