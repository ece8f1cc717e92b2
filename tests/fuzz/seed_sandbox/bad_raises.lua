-- Bad animal file for tests/animal.lua: raises its own error on line 3.
local L0 = 0.2
error("leg length not decided yet")
return {}
