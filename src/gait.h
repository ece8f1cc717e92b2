/*
 * gait.h: the public API of the gait core, one header for its users: the
 * engine, the quadruped and the analysis layers (engine/gait_engine.h,
 * quadruped/gait_quadruped.h, analysis/gait_analysis.h), each on the one
 * before.  The core knows nothing of Lua: the binding (src/lua/) and the
 * executable (src/main.c) sit on top.
 */
#ifndef GAIT_H
#define GAIT_H

#include "analysis/gait_analysis.h"

#endif /* GAIT_H */
