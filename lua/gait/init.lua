-- gait's public namespace, built here and nowhere else: the C functions of
-- gait.core (src/lgait*.c), then each area's exports under their public
-- names.  The areas are modules that return their own tables and require
-- what they use; none of them adds to this one.
--
-- require "gait" finds this file (LUA_PATH with ?/init.lua, as LuaRocks
-- sets it) or gait.so's luaopen_gait, which loads it as gait.init.
local core = require "gait.core"

-- The areas, in an order in which each one's own requires are loaded first.
local A = {}
for _, name in ipairs{ "help", "path", "fit", "plot", "quadruped", "animal", "controller", "run", "cycle", "figures",
                       "draw", "search", "refine", "problem", "continuation", "family", "starting",
                       "acceptance", "rule", "mpi", "jobs", "allometry", "recipe", "traceback" } do
  A[name] = require("gait." .. name)
end
local help, path, fit, plot, quadruped = A.help, A.path, A.fit, A.plot, A.quadruped
local animal, run, cycle, figures, draw = A.animal, A.run, A.cycle, A.figures, A.draw
local search, refine, problem, continuation, starting = A.search, A.refine, A.problem, A.continuation, A.starting
local family = A.family
local acceptance, mpi, jobs, allometry = A.acceptance, A.mpi, A.jobs, A.allometry

local gait = {}
for k, v in pairs(core) do gait[k] = v end
gait.core = core

gait.help = help.help
gait.sharedir = path.sharedir
gait.find_animal = path.find_animal
gait.fit, gait.trend, gait.periodic, gait.reference = fit.fit, fit.trend, fit.periodic, fit.reference
gait.plot = plot.plot
gait.figures = figures
gait.quadruped, gait.quadruped_def = quadruped.build, quadruped.def
gait.animal, gait.paper_animals = animal.new, animal.paper_animals
gait.controller, gait.controllers, gait.find_controller = A.controller.controller, A.controller.controllers, A.controller.find
gait.parameters_of = A.controller.parameters
gait.run, gait.Run, gait.accepts, gait.farley_k_leg = run.run, run.Run, run.accepts, run.farley_k_leg
gait.runs = run.runs
gait.cycle, gait.cycle_hopper, gait.Cycle = cycle.cycle, cycle.cycle_hopper, cycle.Cycle
gait.draw, gait.draw_scene = draw.draw, draw.scene
gait.search, gait.search_defaults, gait.Search = search.search, search.search_defaults, search.Search
gait.refine, gait.refine_defaults, gait.Refine = refine.refine, refine.refine_defaults, refine.Refine
gait.parameter_slot = problem.slot
gait.continue = continuation.continue
gait.family, gait.Family, gait.stride_frequency_line = family.family, family.Family, family.stride_frequency_line
gait.starting, gait.transfer = starting.starting, starting.transfer
gait.acceptance, gait.acceptance_judge, gait.acceptance_rules = acceptance.acceptance, acceptance.judge, acceptance
gait.pick, gait.polish = A.rule.pick, A.rule.polish
gait.mpi, gait.jobs = mpi.info, jobs.run
gait.scale, gait.allometric = allometry.scale, allometry.allometric
-- Settings read when used: a run's progress line after this many seconds
-- on a terminal (false: never); gait.traceback = "full" for every frame at
-- the prompt.
gait.progress_after = run.progress_after

help.bind(gait)
return gait
