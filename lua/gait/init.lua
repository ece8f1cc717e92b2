-- gait's Lua layer, loaded by the C module (src/lgait.c) once its own
-- functions are in the `gait` table.  Each area adds one require line here.
local gait = require "gait"
require "gait.help"
require "gait.path"
require "gait.fit"
require "gait.plot"
require "gait.quadruped"
require "gait.animal"
require "gait.run"
require "gait.cycle"
require "gait.figures"
require "gait.draw"
require "gait.search"
require "gait.refine"
require "gait.continuation"
require "gait.starting"
gait.mpi = require("gait.mpi").info
gait.jobs = require("gait.jobs").run

return gait
