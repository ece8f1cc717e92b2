-- Hostile animal file (tests/hostile.lua): returns a table that contains itself.
local t = { name = "x" }
t.self = t
return t
