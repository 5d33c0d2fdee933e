// The report stage of one participant (internal to studies/): its page and the files beside it,
// made from its own stage outputs alone, so that each participant's report is a job of its own
// (beside the others', on any machine) and the summary only reads the participants' figures.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/studies/run.h"
#include "regard/studies/study.h"
#include "renders.h"
#include "summary.h"

namespace regard::studies::internal {

// What every participant's report of a run shares.
struct ReportContext {
  const Study* study = nullptr;
  const scene::Scene* scene = nullptr;
  const scene::TargetSet* targets = nullptr;
  const SceneBasis* basis = nullptr;
  std::string study_hash;     // of the study file (the provenance every page names)
  std::filesystem::path out;  // the results folder
  bool viewer = false;        // whether the web viewer can be written: the page then frames it
};

// Participant i's files in participants/<id>/: participant.json, attention/<target>.emissive.png
// (its attended targets on its own maximum), scene_attention.glb, renders/ (where `renders` makes
// pictures; the folder is made afresh) and report.html, from its stage outputs: the textures in
// attention/, and `o` and `in` as its events, gaze and bake stages left them. Returns the files
// it wrote. Errors: its textures unreadable, a file that cannot be written, a render that fails.
Result<std::vector<std::filesystem::path>> WriteParticipantReport(const ReportContext& c, std::size_t i,
                                                                  const ParticipantOutcome& o,
                                                                  const ParticipantInput& in,
                                                                  Renders* renders);

// The same as the web viewer frames it on a page ("" without the viewer).
std::string ViewerFrame(bool viewer, const std::string& page);

// Of a page's data files (label, path relative to the page's folder `dir`), those that exist.
std::vector<std::pair<std::string, std::string>> Present(
    const std::filesystem::path& dir, const std::vector<std::pair<std::string, std::string>>& files);

// "age 60, group expert": a participant's attributes as a line.
std::string AttributesText(const Participant& p);

}  // namespace regard::studies::internal
