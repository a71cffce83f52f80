"""Names of the frames ikcompare adds to a model."""

#: The tip frame of every chain model (programmatic or URDF).
EE_FRAME = "ikcompare_tip"
