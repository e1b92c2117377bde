// Option parsing shared by the `sonoservo track` subcommands.
#pragma once

#include <string>

#include "detect/detector.hpp"

namespace sonoservo::host {

/// "robust" or "paper" (DetectorOptions::shaft_method); false for anything else.
inline bool parse_shaft_method(const std::string& name, detect::ShaftMethod& out) {
  if (name == "robust") {
    out = detect::ShaftMethod::kRobust;
  } else if (name == "paper") {
    out = detect::ShaftMethod::kPaperSvd;
  } else {
    return false;
  }
  return true;
}

}  // namespace sonoservo::host
