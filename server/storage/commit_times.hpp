#pragma once

// How long the recorder's batch commits take: four bins per octave from
// 16 µs (bin i holds durations up to 16 µs · 2^(i/4)), about 19 % wide, up to
// some 14 s (shared/core/histogram.hpp).

#include "shared/core/histogram.hpp"

namespace leadtime::storage {

using CommitTimes = Histogram<GeometricBins<16'000, 4, 80>>;

}  // namespace leadtime::storage
