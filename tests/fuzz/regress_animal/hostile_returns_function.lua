-- Hostile animal file (tests/hostile.lua): returns a function.
return { name = "x", f = function() return os end }
