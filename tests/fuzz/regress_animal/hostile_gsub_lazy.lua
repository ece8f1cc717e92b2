-- Hostile animal file (tests/hostile.lua): a polynomial (n^4) lazy pattern.
return { x = ("a"):rep(1e5):gsub(".-.-.-b", "") }
