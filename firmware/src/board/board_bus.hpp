// The board file's bus sections, `canopen:` and `modbus:` (start-up code): which adapter or
// server carries the joints and its timing. Both are optional; their defaults are those of
// CanopenConfig and ModbusConfig in board.hpp. Schema: boards/README.md.
#pragma once

#include "board/board.hpp"

namespace sonoservo::fw::board_yaml {

class Map;

/// Reads `canopen:` and `modbus:` from the top-level mapping into `b` (after the watchdogs,
/// which the heartbeat check needs). Throws the loader's LoadError on a bad field.
void read_bus_sections(const Map& top, Board& b);

}  // namespace sonoservo::fw::board_yaml
