// B-mode images for the alignment loop (world/bmode_align.hpp): the simulated image of a probe's
// plane, and the extraction of the wires' dots from an image, which is what a real front end
// needs before BmodeAligner can run.
//
// Image layout (both sides agree through the image's own geometry, not by convention): pixel
// (i, j) of a 2-D u8 image is at lateral x = −half_width + i·pixel, axial z = j·pixel in the
// probe's frame; the geometry's direction columns are (x̂, ẑ, −ŷ), so index → probe frame [mm]
// is geometry.T_space_index() (and over OpenIGTLink, T_ref_image · that).
//
// The simulated image: speckle (Gaussian around a grey mean, clipped to u8) and, for each dot,
// a Gaussian point-spread function. Extraction: pixels above the image's mean + k·σ, grouped
// into 4-connected blobs; a blob of at least `min_pixels` gives a dot at its weighted centroid
// (weights: brightness above the threshold). Not modelled: real speckle statistics, shadowing,
// reverberation, a wire seen as a line when it lies in the plane.
//
// Lengths mm. Pure logic.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <random>
#include <vector>

#include "volume/volume.hpp"
#include "world/bmode_align.hpp"

namespace sonoservo::world {

struct BmodeImageOptions {
  double pixel_mm = 0.2;        ///< lateral and axial pixel size
  double background = 40.0;     ///< speckle's mean grey level
  double speckle_sigma = 12.0;  ///< its standard deviation
  double dot_peak = 180.0;      ///< a wire's brightness above the background
  double psf_lateral_mm = 0.5;  ///< σ of a wire's point-spread, laterally
  double psf_axial_mm = 0.3;    ///< and axially
};

struct DotExtractOptions {
  double k_sigma = 5.0;        ///< threshold: the image's mean + this × its σ
  std::size_t min_pixels = 4;  ///< smaller blobs are speckle
  std::size_t max_dots = 32;   ///< at most this many blobs, the first found (row order)
};

/// The probe's image (BmodeOptions' half width and depth) showing `dots` (x lateral, z axial
/// [mm], e.g. from simulate_bmode_dots) over speckle.
volume::Volume render_bmode_image(const std::vector<BmodeDot>& dots, const BmodeOptions& field,
                                  const BmodeImageOptions& img, std::mt19937_64& rng);

/// The dots in a 2-D u8 image whose pixel index → probe frame [mm] is `M_probe_index` (4×4):
/// (x, z) of each blob's centroid. Anything else (3-D, other element types, empty) gives none.
std::vector<BmodeDot> extract_bmode_dots(const volume::Volume& image,
                                         const Eigen::Matrix4d& M_probe_index,
                                         const DotExtractOptions& opt = {});

}  // namespace sonoservo::world
