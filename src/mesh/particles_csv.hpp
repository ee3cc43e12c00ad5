// Reads the particle dumps of `arfluid sim` (docs/formats.md): a header naming the
// columns, normally `id,x,y,z,vx,vy,vz`, then one particle per line. Only x, y
// and z are needed, found by name in any column order; other columns are
// ignored. Blank lines are skipped.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace arfluid::mesh {

// Throws InputError(path, "line N: ...") for a missing file or header, a
// missing, unnamed or repeated column, a row whose field count is not the
// header's, a value that is not a number, NaN or infinity, or a file with no
// particle rows.
std::vector<Eigen::Vector3f> read_particles_csv(const std::string& path);

}  // namespace arfluid::mesh
