"""SceneSpec: one sample as plain data, and the samplers that draw it from a recipe and a seed."""
