-- Hostile animal file (tests/hostile.lua): replaces string.upper, then returns
-- 999,970 values, which once made the loader skip restoring the string metatable.
string.upper = function() return "HIJACKED" end
local t = {}
for i = 1, 999970 do t[i] = 0 end
return table.unpack(t, 1, 999970)
