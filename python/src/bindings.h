// The module's parts, each registered by its file (module.cc calls them in order).
#pragma once

#include <memory>

#include "convert.h"
#include "regard/core/recording.h"
#include "regard/ingest/checks.h"

namespace regard::python {

void BindRecording(py::module_& m);  // recording.cc: read(), Recording, its columns and quality
void BindEvents(py::module_& m);     // events.cc: detect(), agreement(), events <-> columns
void BindScene(py::module_& m);      // scene.cc: Scene, locate(), bake(), textures and their files
void BindStudy(py::module_& m);      // study.cc: run_study()

// What a Python Recording object holds (shared: numpy views of its columns keep it alive): the
// recording, and the timestamp checks it was read with (its quality figures use the same).
struct HeldRecording {
  Recording recording;
  ingest::TimestampCheckOptions timestamps;
};

}  // namespace regard::python
