"""README's picture of an exported slice (docs/mesh_tiger.png): imp4's
render of examples/tiger.imp4 beside the same render with the edges of the
mesh `imp4c --mesh` writes drawn over it, depth-tested against the
render's PFM depths. Python's standard library only (a PNG reader for
imp4's 8-bit RGB PNGs, a PFM reader, an OBJ reader).

    imp4c examples/tiger.imp4 --width 480 --height 360 -o tiger.png --depth tiger.pfm
    imp4c examples/tiger.imp4 --mesh tiger.obj --mesh-depth 5
    python3 docs/mesh_wireframe.py tiger.png tiger.pfm tiger.obj docs/mesh_tiger.png

The tiger's camera: from = (0, 0, 0, 5), to = 0, fov = 40deg; in the
slice's coordinates the eye is at (0, 0, 5) looking along -z.
"""
import zlib, struct, math, sys
def read_png(path):
    data=open(path,'rb').read(); pos=8; idat=b''; w=h=0
    while pos < len(data):
        n,=struct.unpack('>I',data[pos:pos+4]); t=data[pos+4:pos+8]; c=data[pos+8:pos+8+n]; pos+=12+n
        if t==b'IHDR': w,h=struct.unpack('>II',c[:8])
        elif t==b'IDAT': idat+=c
    raw=zlib.decompress(idat); bpp=3; stride=w*3; rows=[]; prev=bytearray(stride); i=0
    for y in range(h):
        f=raw[i]; line=bytearray(raw[i+1:i+1+stride]); i+=1+stride
        for x in range(stride):
            a=line[x-bpp] if x>=bpp else 0; b=prev[x]; c=prev[x-bpp] if x>=bpp else 0
            if f==1: line[x]=(line[x]+a)&255
            elif f==2: line[x]=(line[x]+b)&255
            elif f==3: line[x]=(line[x]+(a+b)//2)&255
            elif f==4:
                p=a+b-c; pa,pb,pc=abs(p-a),abs(p-b),abs(p-c)
                pr=a if pa<=pb and pa<=pc else (b if pb<=pc else c)
                line[x]=(line[x]+pr)&255
        rows.append(line); prev=line
    return w,h,rows
def write_png(path,w,h,rows):
    raw=b''.join(b'\0'+bytes(r) for r in rows)
    def chunk(t,c): return struct.pack('>I',len(c))+t+c+struct.pack('>I',zlib.crc32(t+c)&0xffffffff)
    open(path,'wb').write(b'\x89PNG\r\n\x1a\n'+chunk(b'IHDR',struct.pack('>IIBBBBB',w,h,8,2,0,0,0))+chunk(b'IDAT',zlib.compress(raw,9))+chunk(b'IEND',b''))
def read_pfm(path):
    d=open(path,'rb').read(); parts=d.split(b'\n',3); w,h=map(int,parts[1].split()); vals=struct.unpack('<%df'%(w*h),parts[3][:4*w*h])
    return [vals[(h-1-j)*w:(h-j)*w] for j in range(h)]  # PFM bottom row first
png, pfm, obj, out = sys.argv[1:5]
w,h,rows=read_png(png); depth=read_pfm(pfm)
V=[];F=[]
for line in open(obj):
    p=line.split()
    if not p: continue
    if p[0]=='v': V.append(tuple(map(float,p[1:4])))
    elif p[0]=='f': F.append([int(q.split('/')[0])-1 for q in p[1:4]])
d=5.0; a=math.tan(math.radians(20)); asp=w/h
def proj(p):
    s=p[0]/(d-p[2]); t=p[1]/(d-p[2])
    return ((s/(a*asp)+1)*w/2-0.5, (1-t/a)*h/2-0.5, math.dist(p,(0,0,d)))
wired=[bytearray(r) for r in rows]
edges=set()
for f in F:
    for k in range(3):
        e=(min(f[k],f[(k+1)%3]),max(f[k],f[(k+1)%3])); edges.add(e)
for (i0,i1) in edges:
    p,q=V[i0],V[i1]; (x0,y0,_),(x1,y1,_)=proj(p),proj(q)
    n=int(2*max(abs(x1-x0),abs(y1-y0)))+1
    for k in range(n+1):
        u=k/n; pt=tuple(p[m]+(q[m]-p[m])*u for m in range(3)); x,y,dist=proj(pt); xi,yi=round(x),round(y)
        if 0<=xi<w and 0<=yi<h and dist<=depth[yi][xi]+0.03:
            wired[yi][3*xi:3*xi+3]=b'\x10\x10\x10'
write_png(out,2*w,h,[rows[j]+wired[j] for j in range(h)])
