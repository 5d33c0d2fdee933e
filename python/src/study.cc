// regard.run_study(): `regard run` on a study file, its participants' outcomes returned.
#include "regard/studies/study.h"

#include "bindings.h"
#include "regard/studies/run.h"

namespace regard::python {

void BindStudy(py::module_& m) {
  m.def(
      "_run_study",
      [](const std::string& path, const std::string& out, int jobs, bool strict,
         const std::vector<std::string>& participants, const std::string& stage, bool summary_only,
         int bake_jobs, py::object progress) {
        const studies::Study study = Take(studies::LoadStudy(path));
        studies::RunOptions o;
        o.out = out;
        o.jobs = jobs;
        o.strict = strict;
        o.participants = participants;
        o.stage = stage;
        o.summary_only = summary_only;
        o.bake_jobs = bake_jobs;
        Progress report(std::move(progress));
        if (report.active())
          o.progress = [&report](const std::string& step, const std::string& participant, std::size_t done,
                                 std::size_t total, bool) {
            report(participant.empty() ? step : step + " " + participant, static_cast<double>(done),
                   static_cast<double>(total));
          };
        Result<studies::RunSummary> run = InvalidArgument("not run");
        {
          py::gil_scoped_release release;
          run = studies::RunStudy(study, o);
        }
        report.Rethrow();
        const studies::RunSummary summary = Take(std::move(run));
        py::list outcomes;
        for (const studies::ParticipantOutcome& p : summary.participants)
          outcomes.append(
              py::dict(py::arg("participant") = p.id, py::arg("status") = p.status.ok() ? "ok" : "failed",
                       py::arg("error") =
                           p.status.ok() ? py::object(py::none()) : py::object(py::str(p.status.ToString())),
                       py::arg("samples") = p.samples, py::arg("fixations") = p.fixations,
                       py::arg("located") = p.located, py::arg("on_object") = p.on_object,
                       py::arg("back_face") = p.back_face, py::arg("duration_s") = p.duration_s,
                       py::arg("events_cached") = p.events_cached, py::arg("gaze_cached") = p.gaze_cached,
                       py::arg("bake_cached") = p.bake_cached, py::arg("report_cached") = p.report_cached));
        return py::dict(py::arg("out") = summary.out, py::arg("study_hash") = summary.study_hash,
                        py::arg("participants") = outcomes, py::arg("failed") = summary.failed,
                        py::arg("summary_cached") = summary.summary_cached,
                        py::arg("report") = summary.BriefReport());
      },
      py::arg("path"), py::arg("out"), py::arg("jobs"), py::arg("strict"), py::arg("participants"),
      py::arg("stage"), py::arg("summary_only"), py::arg("bake_jobs"), py::arg("progress"));
}

}  // namespace regard::python
