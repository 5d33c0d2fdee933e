// The study's summary stage (internal to studies/): subgroup sums, comparisons with the
// permutation test, the tidy tables, and the reports, from the participants' stage outputs.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/scene/raycast.h"
#include "regard/scene/targets.h"
#include "regard/studies/run.h"
#include "regard/studies/study.h"

namespace regard::studies::internal {

struct ParticipantInput {
  const Participant* participant = nullptr;
  const std::vector<ViewingEvent>* events = nullptr;  // with points of regard (empty if failed)
  Timestamp start = 0;                                // the recording's first sample
  const nlohmann::json* quality = nullptr;            // QualityJson, parsed
  const nlohmann::json* calibration = nullptr;        // the fit's summary, or null
};

// `ok`: indices of the participants whose stages all succeeded; `summary` gives every outcome.
Status WriteSummary(const Study& study, const scene::Scene& scene, const scene::TargetSet& targets,
                    scene::RayCaster& caster, const std::filesystem::path& out,
                    const std::vector<std::size_t>& ok, const RunSummary& summary,
                    const std::vector<ParticipantInput>& participants,
                    const std::function<void(const std::string&)>& progress);

}  // namespace regard::studies::internal
