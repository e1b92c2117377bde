// Pre-shared key files (OS shell). Format: 64 hexadecimal digits (the 32-byte key), optionally
// followed by one newline. Like ssh with private keys, a key file that group or others may
// access is refused.
#pragma once

#include <string>

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol_io {

/// Loads the key at `path`. On failure returns false and sets `error` to a sentence naming the
/// file and the problem (missing, not a regular file, permissions too open, wrong size, not hex).
bool load_key_file(const std::string& path, protocol::Key& key, std::string& error);

/// Writes `key` to `path` with mode 0600: temporary file in the same folder, fsync, rename.
/// Refuses to replace an existing file unless `overwrite`.
bool write_key_file(const std::string& path, const protocol::Key& key, bool overwrite,
                    std::string& error);

/// Short public fingerprint of a key (16 hex digits of a BLAKE2b hash) so an operator can check
/// that host and controller hold the same key without showing it.
std::string key_fingerprint(const protocol::Key& key);

}  // namespace sonoservo::protocol_io
