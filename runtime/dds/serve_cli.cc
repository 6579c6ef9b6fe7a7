// `ctab serve`: the DDS query service as a subcommand of the runtime's ctab
// tool. Compiled into ctab only when ctab_dds is built (runtime/dds/
// CMakeLists.txt adds this file to the ctab target).
#include "runtime/dds/server.h"

namespace ctab::cli {

int RunServe(int argc, char** argv) { return ctab::dds::RunServeCommand(argc, argv); }

}  // namespace ctab::cli
