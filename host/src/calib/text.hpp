// Formatting for the calibration results' messages (the `error` sentences). Pure.
#pragma once

#include <string>

namespace sonoservo::host::calib {

/// printf into a std::string: the sentences of the result structs ("pivot: 3 poses given, ...").
/// At most 320 characters.
__attribute__((format(printf, 1, 2))) std::string sentence(const char* format, ...);
/// `v` with `digits` significant digits (%g), for numbers inside messages.
std::string sig_digits(int digits, double v);

}  // namespace sonoservo::host::calib
