#pragma once
// The subcommands of `fabrica`. Each returns the process exit code and throws Error for
// bad input, which main() reports as one line.

#include "fabrica/extract/volume.h"

namespace fabrica::cli {

class Args;

// The options of reading a volume that the command line sets: --transform (NIfTI), which
// `args` must declare.
ReadOptions volume_read_options(const Args& args);

int info_command(int argc, char** argv);
int extract_command(int argc, char** argv);
int render_command(int argc, char** argv);
int export_command(int argc, char** argv);
int view_command(int argc, char** argv);

}  // namespace fabrica::cli
