"""The siteswap core: notation, validation, state graph, transitions, walks, timing. Pure: no robot, no I/O."""
