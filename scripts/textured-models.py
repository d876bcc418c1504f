#!/usr/bin/env python3
"""Writes the textured models of docs/textures.png into DIR (python3, standard library only):

  planet.gltf   a UV sphere (TEXCOORD_0, normals) with a procedural planet, embedded PNG
  crate.obj     a cube with vt per face and an MTL whose map_Kd is crate.png (planks)
  tiles.gltf    a torus with a checker texture, KHR_texture_transform (scale 8 x 2) and a
                mirrored-repeat sampler
  rainbow.ply   a UV sphere coloured per vertex by its position (no texture: vertex colours)

Usage: scripts/textured-models.py DIR
"""
import base64, json, math, struct, sys, zlib


def png(w, h, pixel):
    """PNG bytes of w x h RGB pixels pixel(x, y) -> (r, g, b)."""
    raw = bytearray()
    for y in range(h):
        raw.append(0)
        for x in range(w):
            raw.extend(bytes(max(0, min(255, int(c))) for c in pixel(x, y)))
    chunk = lambda kind, data: struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
            + chunk(b'IDAT', zlib.compress(bytes(raw), 9)) + chunk(b'IEND', b''))


def gltf(path, positions, normals, uvs, triangles, image, sampler, texture_info_extra=None):
    """A .gltf with one textured primitive, buffer and image as data URIs."""
    f32 = lambda vs: b''.join(struct.pack('<%df' % len(v), *v) for v in vs)
    parts = [f32(positions), f32(normals), f32(uvs), b''.join(struct.pack('<3I', *t) for t in triangles)]
    views, at = [], 0
    for p in parts:
        views.append({'buffer': 0, 'byteOffset': at, 'byteLength': len(p)})
        at += len(p)
    lo = [min(p[k] for p in positions) for k in range(3)]
    hi = [max(p[k] for p in positions) for k in range(3)]
    info = {'index': 0}
    if texture_info_extra:
        info.update(texture_info_extra)
    doc = {
        'asset': {'version': '2.0', 'generator': 'phong scripts/textured-models.py'},
        'extensionsUsed': ['KHR_texture_transform'] if texture_info_extra else [],
        'buffers': [{'byteLength': at, 'uri': 'data:application/octet-stream;base64,' + base64.b64encode(b''.join(parts)).decode()}],
        'bufferViews': views,
        'accessors': [
            {'bufferView': 0, 'componentType': 5126, 'count': len(positions), 'type': 'VEC3', 'min': lo, 'max': hi},
            {'bufferView': 1, 'componentType': 5126, 'count': len(normals), 'type': 'VEC3'},
            {'bufferView': 2, 'componentType': 5126, 'count': len(uvs), 'type': 'VEC2'},
            {'bufferView': 3, 'componentType': 5125, 'count': 3 * len(triangles), 'type': 'SCALAR'},
        ],
        'images': [{'uri': 'data:image/png;base64,' + base64.b64encode(image).decode()}],
        'samplers': [sampler],
        'textures': [{'source': 0, 'sampler': 0}],
        'materials': [{'pbrMetallicRoughness': {'baseColorTexture': info, 'metallicFactor': 0, 'roughnessFactor': 0.45}}],
        'meshes': [{'primitives': [{'attributes': {'POSITION': 0, 'NORMAL': 1, 'TEXCOORD_0': 2}, 'indices': 3, 'material': 0}]}],
        'nodes': [{'mesh': 0}], 'scenes': [{'nodes': [0]}], 'scene': 0,
    }
    if not doc['extensionsUsed']:
        del doc['extensionsUsed']
    with open(path, 'w') as f:
        json.dump(doc, f)


def planet_texture(x, y, w=512, h=256):
    lon, lat = 2 * math.pi * x / w, math.pi * (y / h - 0.5)
    # Continents: a few low-frequency waves on the sphere, thresholded.
    p = (math.cos(lat) * math.cos(lon), math.sin(lat), math.cos(lat) * math.sin(lon))
    n = (math.sin(3.1 * p[0] + 1.3) + math.sin(2.7 * p[1] + 0.4 + 2 * p[2]) + math.sin(4.3 * p[2] - 1.1 + p[0])
         + 0.4 * math.sin(11 * p[0] + 7 * p[1]) + 0.3 * math.sin(13 * p[2] - 5 * p[1]))
    if abs(lat) > 1.25:
        return (235, 240, 245)
    if n > 0.6:
        g = min(1.0, (n - 0.6) / 1.2)
        return (70 + 110 * g, 140 - 40 * g, 50 + 20 * g)
    deep = max(0.0, min(1.0, (0.6 - n) / 2.0))
    return (20, 90 - 50 * deep, 190 - 60 * deep)


def sphere(slices=64, stacks=32):
    pos, nrm, uv, tri = [], [], [], []
    for j in range(stacks + 1):
        v = j / stacks
        phi = math.pi * v
        for i in range(slices + 1):
            u = i / slices
            th = 2 * math.pi * u
            p = (math.sin(phi) * math.cos(th), math.cos(phi), -math.sin(phi) * math.sin(th))
            pos.append(p); nrm.append(p); uv.append((u, v))
    for j in range(stacks):
        for i in range(slices):
            a, b = j * (slices + 1) + i, (j + 1) * (slices + 1) + i
            tri += [(a, b, a + 1), (a + 1, b, b + 1)]
    return pos, nrm, uv, tri


def torus(major=96, minor=48, r0=1.0, r1=0.4):
    pos, nrm, uv, tri = [], [], [], []
    for j in range(minor + 1):
        v = j / minor
        b = 2 * math.pi * v
        for i in range(major + 1):
            u = i / major
            a = 2 * math.pi * u
            c = (math.cos(a), 0.0, -math.sin(a))
            n = (math.cos(b) * c[0], math.sin(b), math.cos(b) * c[2])
            pos.append(tuple(r0 * c[k] + r1 * n[k] for k in range(3))); nrm.append(n); uv.append((u, v))
    for j in range(minor):
        for i in range(major):
            a, b = j * (major + 1) + i, (j + 1) * (major + 1) + i
            tri += [(a, a + 1, b), (a + 1, b + 1, b)]
    return pos, nrm, uv, tri


def crate_texture(x, y, n=256):
    border = 22
    edge = min(x, y, n - 1 - x, n - 1 - y)
    grain = 12 * math.sin(0.35 * x + 3 * math.sin(0.05 * y)) + 6 * math.sin(1.7 * x)
    if edge < border:
        return (120 + grain, 78 + grain / 2, 38)
    if abs((x - y)) < 16 or abs(x + y - n) < 16:  # the diagonal braces
        return (150 + grain, 100 + grain / 2, 52)
    plank = (y // 43) % 2
    return (182 + grain - 18 * plank, 132 + grain / 2 - 12 * plank, 72 - 8 * plank)


def main(d):
    pos, nrm, uv, tri = sphere()
    gltf(d + '/planet.gltf', pos, nrm, uv, tri, png(512, 256, planet_texture),
         {'magFilter': 9729, 'minFilter': 9987, 'wrapS': 10497, 'wrapT': 33071})
    pos, nrm, uv, tri = torus()
    checker = png(64, 64, lambda x, y: (235, 200, 60) if (x // 8 + y // 8) % 2 else (40, 60, 150))
    gltf(d + '/tiles.gltf', pos, nrm, uv, tri, checker, {'wrapS': 33648, 'wrapT': 33648},
         {'extensions': {'KHR_texture_transform': {'scale': [8, 2], 'offset': [0.0, 0.25]}}})
    pos, nrm, _, tri = sphere(48, 24)
    with open(d + '/rainbow.ply', 'wb') as f:
        f.write(('ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n'
                 'property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n'
                 'property uchar green\nproperty uchar blue\nelement face %d\nproperty list uchar uint vertex_indices\n'
                 'end_header\n' % (len(pos), len(tri))).encode())
        for p, n in zip(pos, nrm):
            f.write(struct.pack('<6f', *p, *n) + bytes(int(255 * (0.5 + 0.5 * c)) for c in p))
        for t in tri:
            f.write(struct.pack('<B3I', 3, *t))
    with open(d + '/crate.png', 'wb') as f:
        f.write(png(256, 256, crate_texture))
    with open(d + '/crate.mtl', 'w') as f:
        f.write('newmtl crate\nKa 0.25 0.25 0.25\nKd 1 1 1\nKs 0.1 0.1 0.1\nNs 20\nmap_Kd crate.png\n')
    faces = [((1, 0, 0), (0, 0, -1)), ((-1, 0, 0), (0, 0, 1)), ((0, 1, 0), (1, 0, 0)),
             ((0, -1, 0), (1, 0, 0)), ((0, 0, 1), (1, 0, 0)), ((0, 0, -1), (-1, 0, 0))]
    lines = ['mtllib crate.mtl', 'vt 0 0', 'vt 1 0', 'vt 1 1', 'vt 0 1']
    for k, (n, t) in enumerate(faces):
        s = (n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0])
        for cu, cv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            lines.append('v %g %g %g' % tuple(0.8 * (n[i] + cu * t[i] + cv * s[i]) for i in range(3)))
        lines.append('vn %g %g %g' % n)
    lines.append('usemtl crate')
    for k in range(6):
        q = [4 * k + i + 1 for i in range(4)]
        lines.append('f ' + ' '.join('%d/%d/%d' % (q[i], i + 1, k + 1) for i in range(4)))
    with open(d + '/crate.obj', 'w') as f:
        f.write('\n'.join(lines) + '\n')


if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
