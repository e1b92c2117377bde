// Shared set-up for the fuzz targets: a host and a controller endpoint with an open session,
// built deterministically so every input runs against the same state.
#pragma once

#include <cstdlib>

#include "sonoservo/protocol/endpoint.hpp"

namespace sonoservo::fuzz {

struct Session {
  Session();
  protocol::Endpoint host;
  protocol::Endpoint ctl;
};

/// Aborts (a finding) when `ok` is false.
inline void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace sonoservo::fuzz
