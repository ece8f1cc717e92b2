-- Bad animal file for tests/animal.lua: string.dump is not in the sandbox.
local code = string.dump(function() return 1 end)
return {}
