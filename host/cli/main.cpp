// strand: the command-line front end. All logic lives in strand_host so the
// tests drive the same code.
#include "strand_host/cli.hpp"

int main(int argc, char** argv) {
  return strand::host::runCli(argc, argv);
}
