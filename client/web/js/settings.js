// URL parameters (documented in docs/web-client.md):
//   size=WxH        fixed viewport in pixels (default: the canvas's size)
//   dataset=ID      dataset to open (default: the last visit's, else the first
//                   in the catalog; lastSession.js)
//   method=NAME     method to select at start (default: the last visit's, else
//                   lastSession.js FIRST_VIEW_METHOD)
//   encoding=E      jpeg | png | raw
//   server=URL      WebSocket URL (default: /ws on this page's host)
//   token=T         auth token (else asked for when the server needs one)
//   stats=0         hide the stats overlay at start
//   join=SESSION    watch another client's session (read-only viewer)

export function readSettings(search = location.search) {
    const q = new URLSearchParams(search);
    const size = /^(\d{1,5})x(\d{1,5})$/.exec(q.get('size') || '');
    const wsScheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
    return {
        size: size ? {width: Number(size[1]), height: Number(size[2])} : null,
        dataset: q.get('dataset') || '',
        method: q.get('method') || '',
        encoding: q.get('encoding') || '',
        server: q.get('server') || `${wsScheme}//${location.host}/ws`,
        token: q.get('token') || '',
        stats: q.get('stats') !== '0',
        join: q.get('join') || '',
    };
}
