"""Linear analyses of the dissertation (chapter 3 onward), built from the same model data the
components use."""
