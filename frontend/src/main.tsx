import { StrictMode } from 'react';
import { createRoot } from 'react-dom/client';
import { App } from './App';
import { HostPage } from './host/HostPage';
import { pageView } from './view';
import './styles.css';

const root = document.getElementById('root');
if (root === null) throw new Error('index.html has no #root element');
createRoot(root).render(<StrictMode>{pageView(window.location.search) === 'host' ? <HostPage /> : <App />}</StrictMode>);
