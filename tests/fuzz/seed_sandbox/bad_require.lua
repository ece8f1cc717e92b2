-- Bad animal file for tests/animal.lua: tries to load a module.
local os = require "os"
return {}
