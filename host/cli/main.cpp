// strand: the command-line front end. All logic lives in strand_cli so the
// tests drive the same code.
#include "strand/cli/cli.hpp"

int main(int argc, char** argv) {
  return strand::cli::runCli(argc, argv);
}
