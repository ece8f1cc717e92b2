-- Bad animal file for tests/animal.lua: never finishes (line 4 loops).
local n = 0
while true do
  n = n + 1
end
return {}
