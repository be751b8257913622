"""Files in and out: image files and output targets (``output``), channel textures and
volumes (``textures``), and the Sound pass as WAV (``wav``). Nothing GL here."""
