#pragma once
/// @file
/// @brief Umbrella header of evfuse::events: filters, accumulation, alignment.

#include "evfuse/events/accumulator.hpp"
#include "evfuse/events/alignment.hpp"
#include "evfuse/events/anti_flicker_filter.hpp"
#include "evfuse/events/background_activity_filter.hpp"
#include "evfuse/events/filter.hpp"
#include "evfuse/events/refractory_filter.hpp"
#include "evfuse/events/roi_filter.hpp"
#include "evfuse/events/spatiotemporal_filter.hpp"
