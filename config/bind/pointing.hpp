#pragma once
// YAML binding of the pointing pipeline's parameters (section `pointing:` of
// attentiond.yaml). Defaults are the paper's values (core/pointing/params.hpp).
#include "config/src/reader.hpp"
#include "core/pointing/params.hpp"

namespace att::config {

/// r: the map of the `pointing` section. Sub-maps: head, body, phase, target.
void read(Reader& r, core::pointing::PointingParams& p);

}  // namespace att::config
