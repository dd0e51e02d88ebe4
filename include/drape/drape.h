// drape: a cloth simulator. The public API, in pipeline order.
#pragma once

#include <drape/cache.h>
#include <drape/error.h>
#include <drape/lab.h>
#include <drape/model.h>
#include <drape/output.h>
#include <drape/scene.h>
#include <drape/settings.h>
#include <drape/simulation.h>
#include <drape/state.h>
