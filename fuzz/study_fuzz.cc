// The study file's reader on arbitrary text: a study or an error naming the line and key.
#include <cstdint>
#include <string>

#include "common.h"
#include "regard/studies/study.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)regard::studies::ParseStudy(text, (regard::fuzz::Scratch() / "study.yaml").string());
  return 0;
}
