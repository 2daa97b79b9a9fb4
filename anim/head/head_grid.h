#pragma once
// The built-in head's skin grid: the column azimuths and row elevations the cage is laid
// out on (seen from HeadShape::ray_origin), and which rows and columns carry the lids,
// lips, nostrils and brows. Rows below the eyes are remapped per identity so the nostril
// and lip rows stay on their features.
#include <vector>

#include "anim/head/head_shape.h"

namespace facefarm::anim {

// The skin grid: column azimuths (front midline = column 0, increasing towards +X)
// and row elevations, with the rows and columns that carry features named.
struct HeadGrid {
  std::vector<double> theta;  // radians, size nu
  std::vector<double> phi;    // radians, size nv (bottom to top)
  int nu = 0, nv = 0;
  // Column indices on the subject's left; the right side is nu - j.
  int col_en = 7, col_ex = 15, col_ch = 9;
  int col_nostril0 = 1, col_nostril1 = 3;
  // Row indices.
  int row_lip_lo2 = 0, row_lip_lo1 = 0, row_seam_lo = 0, row_seam_up = 0, row_lip_up1 = 0,
      row_lip_up2 = 0;
  int row_nostril0 = 0, row_nostril1 = 0;
  int row_lid_lo1 = 0, row_lid_lo0 = 0, row_lid_up0 = 0, row_lid_up1 = 0, row_lid_up2 = 0;
  int row_brow = 0;

  int col(int j) const { return ((j % nu) + nu) % nu; }
  int vertex(int i, int j) const { return i * nu + col(j); }
};

// The grid for `shape`: azimuths dense over the mouth, nose and eye fissures, widening
// round to the back; elevations dense over the lips and lids.
HeadGrid make_head_grid(const HeadShape& shape);

}  // namespace facefarm::anim
