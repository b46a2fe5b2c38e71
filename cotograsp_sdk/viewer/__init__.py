"""`coto view`: a local web viewer (viser) of grasp files and hands (docs/viewer.md).

    nodes.py      the hand's links, the object and points as viser scene nodes
    grasp_view.py a grasp file: the grasp list, pre-grasp -> grasp -> squeeze, a PyBullet replay
    hand_view.py  one hand: zones, handprint, workspace
    serve.py      the server: bind, print the URL, run until interrupted
"""
