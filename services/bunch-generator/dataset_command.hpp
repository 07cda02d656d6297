#pragma once
// `bunch-generator dataset`: the offline dataset (no DDS) through the library's write_dataset,
// with a progress bar on stderr.

#include "generator_config.hpp"

#include "datethin/runtime/config.hpp"

#include <iosfwd>

namespace datethin::generator {

// Returns the exit code: 0 written, 1 the files could not be written, 2 bad arguments.
int run_dataset(const DatasetOptions& options, const runtime::Config& config, std::ostream& err);

}  // namespace datethin::generator
