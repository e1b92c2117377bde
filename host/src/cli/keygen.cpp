#include "cli/keygen.hpp"

#include <cstdio>

#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"

namespace sonoservo::host {

int run_keygen(const std::string& path, bool force) {
  if (!protocol::crypto_init()) {
    std::fprintf(stderr, "sonoservo keygen: libsodium failed to initialise\n");
    return 1;
  }
  protocol::Key key{};
  protocol::random_bytes(key);
  std::string error;
  if (!protocol_io::write_key_file(path, key, force, error)) {
    std::fprintf(stderr, "sonoservo keygen: %s\n", error.c_str());
    return 1;
  }
  std::printf("wrote %s (fingerprint %s); copy it to the controller with mode 0600\n", path.c_str(),
              protocol_io::key_fingerprint(key).c_str());
  return 0;
}

}  // namespace sonoservo::host
