// Readers for the MOONS 2016 prototype files (ESO PAF configurations and target lists, in
// focal-plane polar coordinates and MOONS angle conventions), so those real fields can be planned.
#pragma once

#include <string>

#include "scenes/scene.h"

namespace fibertwin {

/// Reads the positioners of a MOONS PAF configuration (`INS.POSn.RFOCAL/THFOCAL/ORIENT/LOCK`).
/// ORIENT (deg) becomes orient_deg; a positioner with LOCK "T" is disabled (see docs/formats.md:
/// the file's comment says the opposite, and every positioner of the 2016 file has "F"). A locked
/// unit starts (and stays) at its INS.FIBREn position; the others start at the model's datum.
Layout read_moons_configuration(const std::string& path, const Model& model);

/// Reads a MOONS target list and matches each line to the layout's positioner, by base position
/// (lines with r_pos, theta_pos) or by id (the 2-positioner test cases). Line forms:
///   r_pos th_pos r_t th_t a1 a2 priority   (a1 a2: "0 1" = R, "1 0" = L, "0 0" = open)
///   r_pos th_pos r_t th_t R|L priority
///   id r_t th_t R|L priority
TargetSet read_moons_targets(const std::string& path, const Layout& layout);

}  // namespace fibertwin
