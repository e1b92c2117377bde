// `sonoservo keygen`: writes a new random pre-shared key file (mode 0600).
#pragma once

#include <string>

namespace sonoservo::host {

/// Returns a process exit code; prints the file name and the key's fingerprint.
int run_keygen(const std::string& path, bool force);

}  // namespace sonoservo::host
