#!/usr/bin/env python3
"""Re-encode 8-bit RGB(A) PNGs with 32 levels per channel (v -> 8*(v//8)+4), Sub filter, zlib 9.

Usage: python3 scripts/quantize_png.py IN.png OUT.png [IN.png OUT.png ...]
Used for the 200x135 figures of docs/colour.md, which are over 300 KB as written by --figure.
"""
import zlib,struct,sys
def read(p):
    d=open(p,'rb').read(); i=8; idat=b''
    while i<len(d):
        n,=struct.unpack('>I',d[i:i+4]); t=d[i+4:i+8]; c=d[i+8:i+8+n]; i+=12+n
        if t==b'IHDR': w,h,bd,ct=struct.unpack('>IIBB',c[:10])
        elif t==b'IDAT': idat+=c
    assert bd==8 and ct in (2,6)
    bpp=3 if ct==2 else 4
    raw=zlib.decompress(idat); stride=w*bpp; out=bytearray(); prev=bytearray(stride); k=0
    for y in range(h):
        f=raw[k]; line=bytearray(raw[k+1:k+1+stride]); k+=1+stride
        for x in range(stride):
            a=line[x-bpp] if x>=bpp else 0; b=prev[x]; c=prev[x-bpp] if x>=bpp else 0
            if f==1: line[x]=(line[x]+a)&255
            elif f==2: line[x]=(line[x]+b)&255
            elif f==3: line[x]=(line[x]+(a+b)//2)&255
            elif f==4:
                p=a+b-c; pa,pb,pc=abs(p-a),abs(p-b),abs(p-c)
                pr=a if pa<=pb and pa<=pc else (b if pb<=pc else c)
                line[x]=(line[x]+pr)&255
        out+=line; prev=line
    return w,h,bpp,out
def write(p,w,h,bpp,px):
    stride=w*bpp; raw=bytearray()
    for y in range(h):
        line=px[y*stride:(y+1)*stride]
        sub=bytearray((line[x]-(line[x-bpp] if x>=bpp else 0))&255 for x in range(stride))
        raw+=b'\x01'+sub
    def chunk(t,d): return struct.pack('>I',len(d))+t+d+struct.pack('>I',zlib.crc32(t+d))
    ct=2 if bpp==3 else 6
    open(p,'wb').write(b'\x89PNG\r\n\x1a\n'+chunk(b'IHDR',struct.pack('>IIBBBBB',w,h,8,ct,0,0,0))+chunk(b'IDAT',zlib.compress(bytes(raw),9))+chunk(b'IEND',b''))
for src,dst in zip(sys.argv[1::2],sys.argv[2::2]):
    w,h,bpp,px=read(src)
    q=bytearray(min(255,(v//8)*8+4) for v in px)
    write(dst,w,h,bpp,q)
