// drape: a cloth simulator. The core library's public API, in pipeline order. The textile lab
// (lab.h) and pictures (render.h) are libraries of their own on top of it.
#pragma once

// Settings, validated once, and the scene files that fill them.
#include <drape/error.h>
#include <drape/scene.h>
#include <drape/settings.h>
#include <drape/solvers.h>

// The model (topology and rest state) and the state (positions, velocities).
#include <drape/kinematics.h>
#include <drape/model.h>
#include <drape/state.h>

// The simulation, and what it records of each frame.
#include <drape/frame_data.h>
#include <drape/simulation.h>

// The writers: OBJ frames, CSV files, pictures, run records and animation caches.
#include <drape/cache.h>
#include <drape/output.h>
