-- Hostile animal file (tests/hostile.lua): each insert shifts 3e5 elements.
local t = {}
for i = 1, 3e5 do t[i] = i end
for i = 1, 1e6 do table.insert(t, 1, 0) end
return {}
