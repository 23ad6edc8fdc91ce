#pragma once
// `chutectl plot FILE.h5 [-o DIR]`: the recording's profiles and energy
// trace as PNGs, drawn by the Python package (chute.plot, matplotlib);
// the paths of the pictures on `out`, one per line.
#include <optional>
#include <ostream>
#include <string>

namespace chute::client {

// Exit code: 0; 2 for a file chute.plot cannot read (its message on stderr);
// 3 when Python or the package cannot be run (the message says which).
int plot_file(const std::string& path, const std::string& out_dir, std::optional<double> average_from,
              std::ostream& out, std::ostream& err);

}  // namespace chute::client
