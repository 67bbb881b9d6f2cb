"""Hand and body models: the built-in Anny rigs (exported once to numpy), MANO and SMPL+H readers."""
