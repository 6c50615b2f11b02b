"""Reads mesh files with trimesh, a reader imp4 did not write, for
tests/mesh.rs: one line per mesh in each file, tab-separated:

    PATH  NAME  WATERTIGHT  WINDING_CONSISTENT  VOLUME  FACES  R G B

where R G B is the colour trimesh read (a vertex colour, or the
material's base or diffuse colour), as 0-255 integers, or `-` for none.

Usage: python read_with_trimesh.py FILE...
"""

import sys

import trimesh


def colour(geometry):
    visual = geometry.visual
    if visual.kind == "vertex":
        return visual.vertex_colors[0][:3]
    material = getattr(visual, "material", None)
    for name in ("baseColorFactor", "diffuse"):
        value = getattr(material, name, None)
        if value is not None:
            return value[:3]
    return None


def main(paths):
    for path in paths:
        # A scene always, so that every file is read the same way: one
        # geometry per object (OBJ), mesh (glTF), or the whole file.
        scene = trimesh.load(path, force="scene")
        for name, geometry in scene.geometry.items():
            rgb = colour(geometry)
            rgb = "-" if rgb is None else " ".join(str(int(c)) for c in rgb)
            print(
                "\t".join(
                    [
                        path,
                        name,
                        str(geometry.is_watertight),
                        str(geometry.is_winding_consistent),
                        repr(float(geometry.volume)),
                        str(len(geometry.faces)),
                        rgb,
                    ]
                )
            )


if __name__ == "__main__":
    main(sys.argv[1:])
