// Loading the image module (see image_io.h): next to the running program, where REGARD_IMAGE_IO
// says, or where the build put it; loaded once per process, on first use.
#pragma once

#include "image_io.h"
#include "regard/core/status.h"

namespace regard::heatmap::detail {

Result<ImageIo*> ImageIoModule();

}  // namespace regard::heatmap::detail
