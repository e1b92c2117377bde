// Loads and validates a board description (boards/*.yaml). Start-up code: allocates, reads the
// file; never called from the control loop.
//
// Errors read `FILE:LINE:COLUMN: FIELD.PATH: what is wrong`, e.g.
//   boards/phantom.yaml:14:17: joints[2].limits.velocity: must be > 0 (got -3)
// Lines and columns count from 1. A missing field points at the key of the mapping that should
// hold it; malformed YAML gives the parser's message at its position.
#pragma once

#include <string>

#include "board/board.hpp"

namespace sonoservo::fw {

/// Reads and checks the board file at `path`. On success fills `out` and returns true; on
/// failure leaves `out` unchanged, sets `error` and returns false.
bool load_board(const std::string& path, Board& out, std::string& error);

/// The same for YAML text already in memory; `file_name` stands for the file in messages.
bool load_board_from_string(const std::string& yaml, const std::string& file_name, Board& out,
                            std::string& error);

}  // namespace sonoservo::fw
