-- Hostile animal file (tests/hostile.lua): each instruction copies 4 MB.
local big = ("x"):rep(4e6)
while true do local y = big .. "" end
