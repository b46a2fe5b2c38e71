"""Pictures of hands and grasps as shaded meshes (docs/rendering.md).

    scene.py    what is in a picture: posed hand links, the object, zone-coloured points
    colours.py  one colour per canonical zone, by finger
    tiny.py     PyBullet's TinyRenderer: offscreen, CPU only, no display
    sheet.py    multi-view sheets with a legend, turntable GIFs
    grasp.py    the entry points the CLI and the bench call

The same Scene feeds the web viewer (viewer/), so a picture and the viewer show the same
geometry: the hand's collision meshes, which are what the handprint is sampled from.
"""
