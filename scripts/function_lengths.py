#!/usr/bin/env python3
"""Function lengths: lists every function body longer than LIMIT lines in the given C++ files.

    python3 scripts/function_lengths.py LIMIT FILE...      # exit 1 when one is longer

A brace scanner (comments, strings and raw strings stripped first): a top-level '{' whose text
before it ends in ')' plus qualifiers, and is not an if/for/while/switch/catch, opens a function
(a lambda inside one counts with its function). The count is inclusive of both brace lines.
CONVENTIONS: over ~100 lines is a smell, over 120 a defect; .ci/run checks 120 outside tests/.
"""
import re, sys, pathlib
def strip(src):
    out=[];i=0;n=len(src)
    while i<n:
        c=src[i]
        if src.startswith('//',i):
            j=src.find('\n',i); j=n if j<0 else j; out.append(' '*(j-i)); i=j
        elif src.startswith('/*',i):
            j=src.find('*/',i+2); j=n if j<0 else j+2; out.append(re.sub(r'[^\n]',' ',src[i:j])); i=j
        elif c=='R' and src.startswith('R"',i):
            m=re.match(r'R"([^(]*)\(',src[i:]); 
            if m:
                end=')'+m.group(1)+'"'; j=src.find(end,i); j=n if j<0 else j+len(end)
                out.append(re.sub(r'[^\n]',' ',src[i:j])); i=j
            else: out.append(c); i+=1
        elif c in '"\'':
            if c=="'" and i>0 and (src[i-1].isalnum()): out.append(c); i+=1; continue
            j=i+1
            while j<n and src[j]!=c:
                j+= 2 if src[j]=='\\' else 1
            out.append(c+' '*(j-i-1)+c if j<n else ''); i=j+1
        else: out.append(c); i+=1
    return ''.join(out)
limit=int(sys.argv[1]); bad=0
for f in sys.argv[2:]:
    s=strip(pathlib.Path(f).read_text())
    depth=0; stack=[]
    for m in re.finditer(r'[{}]',s):
        if m.group()=='{':
            head=s[max(0,m.start()-300):m.start()]
            # function if preceded by ')' possibly with qualifiers
            h=re.sub(r'\s+',' ',head)
            isfn=bool(re.search(r'\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>&*, ]+|\s)*$',h)) and not re.search(r'\b(if|for|while|switch|catch)\s*\([^;{}]*\)\s*$',h)
            stack.append((m.start(),isfn))
        else:
            if not stack: continue
            st,isfn=stack.pop()
            if isfn and not any(x[1] for x in stack):
                l0=s.count('\n',0,st)+1; l1=s.count('\n',0,m.start())+1
                if l1-l0+1>limit:
                    name=re.sub(r'\s+',' ',s[max(0,st-160):st]).strip()[-90:]
                    print(f"{f}:{l0}: {l1-l0+1} lines: {name}"); bad+=1
sys.exit(1 if bad else 0)
