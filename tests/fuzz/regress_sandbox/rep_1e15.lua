-- Hostile animal file (tests/hostile.lua): one C call of 1e15 iterations.
return { x = string.rep("", 1e15) }
