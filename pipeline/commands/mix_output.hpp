// SPDX-License-Identifier: MIT
// The HDF5 layout of `admix mix` beyond its time series (described in mix_command.cpp's file
// comment): the particle frames with the carrier poses and wall motion, and the cell's walls as
// meshes with their definitions (for export-vtk and ParaView).
#pragma once

#include "dem_micro/scenes/mixer.hpp"
#include "pipeline/io/h5.hpp"

#include <Eigen/Core>

#include <vector>

namespace admix::pipeline::mix_output {

// /particles/mix frames, /mix/body_pose and /mix/wall_motion per frame.
void write_frames(io::H5Writer& w, const dem::MixerResult& r);

// /mix/walls/<k>: a triangle mesh of each wall at t = 0 of the drive and its definition.
void write_walls(io::H5Writer& w, const std::vector<dem::WallDef>& walls, const Eigen::Vector3d& box);

}  // namespace admix::pipeline::mix_output
