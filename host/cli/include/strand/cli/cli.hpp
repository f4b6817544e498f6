// Entry point of the `strand` command line. Returns the process exit code:
// 0 success, 2 bad input (one-line error on stderr), 1 internal failure.
#pragma once

namespace strand::cli {

int runCli(int argc, char** argv);

}  // namespace strand::cli
