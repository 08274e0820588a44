namespace solidray {}
