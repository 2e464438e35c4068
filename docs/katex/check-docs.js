// Renders every $…$ and $$…$$ of the crates' rustdoc pages with KaTeX (strict), as the
// header docs/katex-header.html does in a browser, and fails on any that does not parse.
// Usage: node docs/katex/check-docs.js target/doc
const katex = require(process.env.KATEX_JS || require('path').join(__dirname, 'katex.min.js'));
const fs = require('fs'), path = require('path');
function walk(d, out) { for (const f of fs.readdirSync(d)) { const p = path.join(d, f); const s = fs.statSync(p); if (s.isDirectory()) walk(p, out); else if (p.endsWith('.html')) out.push(p); } return out; }
const files = walk(process.argv[2], []).filter(f => /bucklebot_|xtask/.test(f));
let n = 0, bad = new Map();
for (const f of files) {
  let html = fs.readFileSync(f, 'utf8');
  // text outside <pre>/<code>/<script>
  html = html.replace(/<(pre|code|script|style)[\s\S]*?<\/\1>/g, '');
  const text = html.replace(/<[^>]+>/g, '').replace(/&amp;/g,'&').replace(/&lt;/g,'<').replace(/&gt;/g,'>').replace(/&quot;/g,'"').replace(/&#39;/g,"'");
  const re = /\$\$([\s\S]+?)\$\$|\$([^$\n]+?)\$/g; let m;
  while ((m = re.exec(text))) { n++; const tex = (m[1] || m[2]).replace(/[\u2018\u2019]/g, "'"); try { katex.renderToString(tex, { displayMode: !!m[1], throwOnError: true, strict: (code, msg) => { bad.set(tex, "strict: " + msg.slice(0,60) + " @ " + path.basename(f)); return "ignore"; } }); } catch (e) { bad.set(tex, (e.message||'').slice(0,80) + ' @ ' + path.basename(path.dirname(f)) + '/' + path.basename(f)); } }
}
console.log(files.length + ' pages, ' + n + ' formulas, ' + bad.size + ' distinct failing');
for (const [k, v] of [...bad].slice(0, 30)) console.log(JSON.stringify(k).slice(0,90), '=>', v);
if (bad.size > 0 || n === 0) process.exit(1);
