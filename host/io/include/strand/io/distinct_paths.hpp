// Refuses, before any work, an output that would overwrite one of the
// command's inputs or another of its outputs (docs/reliability.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace strand::io {

// A command-line path and the option (or positional name) that gave it.
struct NamedPath {
  std::string name;
  std::optional<std::string> path;
};

// Throws InvalidArgument naming both when an output is the same file as an
// input or as another output: same weakly canonical path, or, for files that
// exist, the same inode (a hard link or a symlink). Unset paths are skipped.
// With `outputsAreFolders` (a sequence run: each output is a folder of
// distinctly named files) outputs may share a folder; only inputs are checked.
void requireDistinctOutputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs,
                            bool outputsAreFolders = false);

}  // namespace strand::io
