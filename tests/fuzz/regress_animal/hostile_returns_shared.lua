-- Hostile animal file (tests/hostile.lua): a 2^40-leaf tree of shared tables.
local t = { 1 }
for i = 1, 40 do t = { t, t } end
return { name = "x", t = t }
