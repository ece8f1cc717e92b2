error("custom", 0)
