"""Drawing ontologies and networks (``semnet show``): the scene, its layout, DOT and figures."""
