#pragma once

// The haptics thread's timing statistics (periods, work per cycle, period
// error): 1 µs bins centred on whole microseconds up to 5 ms, so a period
// reads to the half microsecond; longer ones read as the maximum.

#include "shared/core/histogram.hpp"

namespace leadtime::haptics {

using LoopHistogram = Histogram<LinearBins<500, 1000, 5000>>;

}  // namespace leadtime::haptics
