// ctab-serve: the DDS query service as its own binary (the same code as
// `ctab serve`).
#include "runtime/dds/server.h"

int main(int argc, char** argv) { return ctab::dds::RunServeCommand(argc, argv); }
