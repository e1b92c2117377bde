// EPT (energy profile) peak alignment (docs/calibration.md; seed 001, section 3 and Table 2):
// a hydrophone or element is stepped across the beam and the received amplitude recorded at
// each position; the beam axis is where the amplitude peaks. find_peak locates the peak to a
// fraction of the step. Positions in mm; values in any positive unit. Pure: Eigen only.
#pragma once

#include <cstddef>
#include <span>
#include <string>

namespace sonoservo::host::calib {

enum class PeakFit {
  kParabolic,  ///< Parabola on the values.
  kGaussian,   ///< Parabola on log(values) (exact for a Gaussian beam profile; values > 0).
};

struct PeakResult {
  bool ok = false;
  std::string error;              ///< Why ok is false, as a sentence; empty when ok.
  double peak_position_mm = 0.0;  ///< Sub-sample position of the fitted maximum.
  double peak_value = 0.0;        ///< Fitted value there.
  std::size_t sample_index = 0;   ///< Index of the largest sample (input order).
  PeakFit fit = PeakFit::kGaussian;
  /// RMS difference [value units] between the fitted curve and the samples of the fit window
  /// (0 for the 3-point fit, which passes through its samples).
  double fit_rms = 0.0;
};

/// Peak of a scan: takes the largest sample, fits a parabola (on the values or on their
/// logarithm) through it and half_window neighbours on each side by least squares (1 = the
/// exact 3-point fit; the window is cut at the scan's ends), and returns the vertex. The
/// positions need not be evenly spaced but must be strictly monotonic (increasing or
/// decreasing). Fails with a message on: fewer than 3 samples, sizes that differ, non-finite
/// values, non-monotonic positions, non-positive values for kGaussian, the largest sample at
/// either end of the scan ("extend the scan"), or a fit without a maximum inside the window.
PeakResult find_peak(std::span<const double> position_mm, std::span<const double> value,
                     PeakFit fit = PeakFit::kGaussian, std::size_t half_window = 1);

}  // namespace sonoservo::host::calib
