#pragma once
// chute_io refuses with chute_files' errors: Error for a file that cannot be
// written or read, FormatError for one that is not what it should be.
#include "chute_files/errors.hpp"

namespace chute_io {

using chute_files::Error;
using chute_files::FormatError;

}  // namespace chute_io
