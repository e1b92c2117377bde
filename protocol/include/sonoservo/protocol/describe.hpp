// Human-readable names and sentences for protocol enumerations (for logs, the console and
// error messages). Unknown values give "unknown".
#pragma once

#include "sonoservo/protocol/endpoint.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol {

const char* to_string(MsgType t);
const char* to_string(CommandCode c);
const char* to_string(Mode m);
const char* to_string(FaultCode f);
const char* to_string(Reaction r);
const char* to_string(RxError e);
const char* to_string(SendError e);
/// A plain sentence saying why something was refused, e.g. for a NACK.
const char* explain(Reason r);

}  // namespace sonoservo::protocol
