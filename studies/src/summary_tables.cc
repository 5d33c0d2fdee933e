// WriteSummaryTables: the study's tidy tables (long format, for R and pandas) from its figures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "regard/core/files.h"
#include "summary.h"

namespace regard::studies::internal {
namespace {

namespace fs = std::filesystem;

// CSV: a field quoted where it must be; numbers in the shortest form that reads back, NA for NaN.
std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
std::string Csv(double v) {
  if (!std::isfinite(v)) return "NA";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// One row a participant: its attributes (NA where it has none), outcome and counts.
std::string ParticipantsCsv(const Study& study, const StudySummary& f, const RunSummary& summary) {
  std::set<std::string> attribute_names;
  for (const Participant& p : study.participants)
    for (const auto& [k, v] : p.attributes)
      if (k != "id") attribute_names.insert(k);
  std::string csv = "participant";
  for (const std::string& a : attribute_names) csv += ',', csv += Csv(a);
  csv += ",status,samples,duration_s,fixations,located,on_object,objects,error\n";
  for (std::size_t i = 0; i < study.participants.size(); ++i) {
    const Participant& p = study.participants[i];
    const ParticipantOutcome& o = summary.participants[i];
    csv += Csv(p.id);
    for (const std::string& a : attribute_names) {
      const auto it = p.attributes.find(a);
      csv += ',';
      csv += it == p.attributes.end() ? std::string("NA") : Csv(it->second.text);
    }
    if (!o.status.ok()) {  // no figures: NA, not 0
      csv += ",failed,NA,NA,NA,NA,NA,NA," + Csv(o.status.message()) + "\n";
      continue;
    }
    csv += ",ok," + Csv(static_cast<double>(o.samples)) + "," + Csv(o.duration_s) + "," +
           Csv(static_cast<double>(o.fixations)) + "," + Csv(static_cast<double>(o.located)) + "," +
           Csv(static_cast<double>(o.on_object)) + "," + Csv(static_cast<double>(f.participants[i].objects.size())) +
           ",\n";
  }
  return csv;
}

// Per participant done × trial × object × measure: the objects it looked at by dwell, then every
// other object it could have looked at, at zero (0 s, 0 fixations, times NA), as mixed models need
// them. A recording without trials has one row set, with trial and condition empty.
std::string ObjectsCsv(const Study& study, const StudySummary& f) {
  std::string csv = "participant,trial,condition,object,measure,value\n";
  auto rows = [&](const std::string& lead, const std::map<std::string, ObjectMeasures>& objects) {
    std::vector<std::pair<std::string, ObjectMeasures>> by_dwell(objects.begin(), objects.end());
    std::stable_sort(by_dwell.begin(), by_dwell.end(),
                     [](const auto& a, const auto& b) { return a.second.dwell_s > b.second.dwell_s; });
    auto add = [&](const std::string& object, const ObjectMeasures& m) {
      for (const auto& [k, v] : MeasureList(m)) csv += lead + Csv(object) + "," + k + "," + Csv(v) + "\n";
    };
    for (const auto& [object, m] : by_dwell) add(object, m);
    for (const std::string& object : f.objects)
      if (!objects.count(object)) add(object, ObjectMeasures{});
  };
  for (std::size_t i : f.ok) {
    const ParticipantFigures& p = f.participants[i];
    const std::string id = Csv(study.participants[i].id) + ",";
    if (p.trials.empty()) rows(id + ",,", p.objects);
    for (const TrialFigures& t : p.trials) rows(id + Csv(t.trial) + "," + Csv(t.condition) + ",", t.objects);
  }
  return csv;
}

// Per participant done × trial: where it lies, how much of it was analysed, its fixations and the
// dwell on objects in it.
std::string TrialsCsv(const Study& study, const StudySummary& f) {
  std::string csv = "participant,trial,condition,start_s,end_s,analysed_s,fixations,dwell_s\n";
  for (std::size_t i : f.ok)
    for (const TrialFigures& t : f.participants[i].trials) {
      double dwell = 0;
      for (const auto& [o, m] : t.objects) dwell += m.dwell_s;
      csv += Csv(study.participants[i].id) + "," + Csv(t.trial) + "," + Csv(t.condition) + "," + Csv(t.start_s) +
             "," + Csv(t.end_s) + "," + Csv(t.analysed_s) + "," + Csv(static_cast<double>(t.fixations)) + "," +
             Csv(dwell) + "\n";
    }
  return csv;
}

// Per subgroup × condition × object × measure: members counted, mean and SD; condition empty over
// the whole analysed part, else over the members with trials in that condition.
std::string SubgroupObjectsCsv(const Study& study, const StudySummary& f) {
  std::string csv = "subgroup,condition,object,measure,n,mean,sd\n";
  auto rows = [&](const std::string& lead, const std::vector<SubgroupObject>& objects) {
    for (const SubgroupObject& o : objects)
      for (const MeasureStats& m : o.measures)
        csv += lead + Csv(o.object) + "," + m.measure + "," + Csv(static_cast<double>(m.n)) + "," + Csv(m.mean) + "," +
               Csv(m.sd) + "\n";
  };
  for (std::size_t g = 0; g < f.subgroups.size(); ++g) {
    const std::string name = Csv(study.subgroups[g].name) + ",";
    rows(name + ",", f.subgroups[g].objects);
    for (const ConditionFigures& c : f.subgroups[g].conditions) rows(name + Csv(c.condition) + ",", c.objects);
  }
  return csv;
}

// Per comparison × object (each target, "objects", "scene") × measure.
std::string SimilarityCsv(const StudySummary& f) {
  std::string csv = "comparison,a,b,object,measure,value\n";
  for (const ComparisonFigures& c : f.comparisons) {
    const std::string lead =
        Csv(c.name) + "," + Csv(c.label_a) + "," + Csv(c.label_b) + ",";
    for (const ComparisonRow& r : c.rows) {
      const Similarity& s = r.similarity;
      for (const auto& [k, v] : std::vector<std::pair<std::string, double>>{
               {"cc", s.cc}, {"sim", s.sim}, {"kl_ab", s.kl_ab}, {"kl_ba", s.kl_ba}, {"js", s.js}, {"p_js", r.p},
               {"q_js", r.q}, {"p_js_holm", r.p_holm}})
        csv += lead + Csv(r.object) + "," + k + "," + Csv(v) + "\n";
    }
  }
  return csv;
}

}  // namespace

Status WriteSummaryTables(const Study& study, const StudySummary& f, const RunSummary& summary,
                          const fs::path& out) {
  const fs::path tables = out / "tables";
  std::error_code ec;
  fs::create_directories(tables, ec);
  if (ec) return IoError(tables.string() + ": cannot create the folder: " + ec.message());
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "participants.csv", ParticipantsCsv(study, f, summary)));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "objects.csv", ObjectsCsv(study, f)));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "trials.csv", TrialsCsv(study, f)));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "subgroup_objects.csv", SubgroupObjectsCsv(study, f)));
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(tables / "similarity.csv", SimilarityCsv(f)));
  return WriteFileAtomically(tables / "provenance.json", Provenance(study, summary.study_hash).dump(2));
}

}  // namespace regard::studies::internal
