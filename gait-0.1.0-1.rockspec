-- luarocks make [--tree DIR]: builds gait with its Makefile and installs
-- the C core as gait.core (gait/core.so), the Lua layer as gait.* and the
-- executable, so that require "gait" works from the tree's paths.
rockspec_format = "3.0"
package = "gait"
version = "0.1.0-1"
source = {
  url = "git+file://.",
}
description = {
  summary = "Running quadrupeds (Herr, Huang & McMahon 2002): simulation, search, analysis",
}
dependencies = {
  "lua >= 5.4, < 5.5",
}
external_dependencies = {
  GSL = { header = "gsl/gsl_version.h" },
}
build = {
  type = "make",
  build_target = "rock",
  install_target = "rock-install",
  install_variables = {
    ROCK_LIBDIR = "$(LIBDIR)",
    ROCK_LUADIR = "$(LUADIR)",
    ROCK_BINDIR = "$(BINDIR)",
  },
}
