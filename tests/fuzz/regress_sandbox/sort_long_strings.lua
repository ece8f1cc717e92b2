-- Hostile animal file (tests/hostile.lua): sorting references to one 4 MB string.
local big = ("x"):rep(4e6)
local t = {}
for i = 1, 2e5 do t[i] = big end
table.sort(t)
return {}
