// regard — 3D eye-tracking studies and Attention Textures. `regard --help` lists the subcommands.
#include <iostream>

#include "commands.h"

namespace regard::app {
int g_exit_code = 0;
}

int main(int argc, char** argv) {
  CLI::App app{
      "regard: eye-tracking studies in 3D — read tracker logs, check their quality, detect fixations, "
      "saccades, pursuit and blinks, and (in later versions) bake per-object Attention Textures.",
      "regard"};
  app.set_version_flag("-V,--version", std::string("regard ") + REGARD_VERSION);
  app.require_subcommand(1);
  regard::app::AddInspect(app);
  regard::app::AddSimulate(app);
  regard::app::AddFormats(app);
  regard::app::AddEvents(app);
  regard::app::AddAgreement(app);
  CLI11_PARSE(app, argc, argv);
  return regard::app::g_exit_code;
}
