-- Bad animal file for tests/animal.lua: reaching string.dump through the
-- string metatable (("").dump) must fail too.
local code = (""):dump()
return {}
